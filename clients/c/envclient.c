/* envclient.c - see envclient.h. C99, libcurl. */
#include "envclient.h"

#include <curl/curl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct envc_client {
    CURL *curl;
    char base[512];
    char key_header[300];
    char error[1024];
    char *body;
    size_t len, cap;
};

static size_t on_data(char *ptr, size_t size, size_t n, void *user) {
    envc_client *c = (envc_client *)user;
    size_t add = size * n;
    if (c->len + add + 1 > c->cap) {
        size_t cap = (c->cap ? c->cap * 2 : 4096);
        while (cap < c->len + add + 1) cap *= 2;
        char *p = (char *)realloc(c->body, cap);
        if (!p) return 0;
        c->body = p;
        c->cap = cap;
    }
    memcpy(c->body + c->len, ptr, add);
    c->len += add;
    c->body[c->len] = '\0';
    return add;
}

envc_client *envc_open(const char *base_url) {
    static int initialised = 0;
    if (!initialised) {
        curl_global_init(CURL_GLOBAL_DEFAULT);
        initialised = 1;
    }
    envc_client *c = (envc_client *)calloc(1, sizeof *c);
    if (!c) return NULL;
    c->curl = curl_easy_init();
    if (!c->curl) {
        free(c);
        return NULL;
    }
    snprintf(c->base, sizeof c->base, "%s", base_url);
    size_t n = strlen(c->base);
    while (n > 0 && c->base[n - 1] == '/') c->base[--n] = '\0';
    return c;
}

void envc_close(envc_client *c) {
    if (!c) return;
    curl_easy_cleanup(c->curl);
    free(c->body);
    free(c);
}

void envc_set_api_key(envc_client *c, const char *key) {
    snprintf(c->key_header, sizeof c->key_header, "X-API-Key: %s", key ? key : "");
}

const char *envc_last_error(const envc_client *c) { return c->error; }

/* The number after "key": in a flat JSON object (NULL if absent). */
static const char *find_key(const char *json, const char *key) {
    char pat[128];
    snprintf(pat, sizeof pat, "\"%s\":", key);
    const char *p = strstr(json, pat);
    if (!p) return NULL;
    p += strlen(pat);
    while (*p == ' ') p++;
    return p;
}

static int number(const char *json, const char *key, double *out) {
    const char *p = find_key(json, key);
    char *end;
    if (!p) return -1;
    *out = strtod(p, &end);
    return end == p ? -1 : 0;
}

static int vector3(const char *json, const char *key, double out[3]) {
    const char *p = find_key(json, key);
    char *end;
    if (!p || *p != '[') return -1;
    p++;
    for (int i = 0; i < 3; i++) {
        while (*p == ' ' || *p == ',') p++;
        out[i] = strtod(p, &end);
        if (end == p) return -1;
        p = end;
    }
    return 0;
}

static void copy_detail(envc_client *c, long status) {
    const char *p = c->body ? find_key(c->body, "detail") : NULL;
    if (p && *p == '"') {
        size_t i = 0;
        p++;
        while (*p && *p != '"' && i + 1 < sizeof c->error) {
            if (*p == '\\' && p[1]) p++;
            c->error[i++] = *p++;
        }
        c->error[i] = '\0';
    } else {
        snprintf(c->error, sizeof c->error, "HTTP %ld", status);
    }
}

static int get(envc_client *c, const char *path) {
    char url[2048];
    struct curl_slist *headers = NULL;
    long status = 0;
    snprintf(url, sizeof url, "%s%s", c->base, path);
    c->len = 0;
    if (c->body) c->body[0] = '\0';
    c->error[0] = '\0';
    curl_easy_reset(c->curl);
    curl_easy_setopt(c->curl, CURLOPT_URL, url);
    curl_easy_setopt(c->curl, CURLOPT_WRITEFUNCTION, on_data);
    curl_easy_setopt(c->curl, CURLOPT_WRITEDATA, c);
    curl_easy_setopt(c->curl, CURLOPT_TIMEOUT, 30L);
    headers = curl_slist_append(headers, "Accept: application/json");
    if (c->key_header[0]) headers = curl_slist_append(headers, c->key_header);
    curl_easy_setopt(c->curl, CURLOPT_HTTPHEADER, headers);
    CURLcode rc = curl_easy_perform(c->curl);
    curl_slist_free_all(headers);
    if (rc != CURLE_OK) {
        snprintf(c->error, sizeof c->error, "%s", curl_easy_strerror(rc));
        return -1;
    }
    curl_easy_getinfo(c->curl, CURLINFO_RESPONSE_CODE, &status);
    if (status >= 400 || !c->body) {
        copy_detail(c, status);
        return (int)(status ? status : -1);
    }
    return 0;
}

int envc_get(envc_client *c, const char *path_and_query, char *buf, size_t buflen) {
    int rc = get(c, path_and_query);
    if (buf && buflen) snprintf(buf, buflen, "%s", c->body ? c->body : "");
    return rc;
}

int envc_atmosphere_at(envc_client *c, const char *model, double alt_m, double lat_deg,
                       double lon_deg, envc_atmosphere *out) {
    char path[512];
    int n = snprintf(path, sizeof path, "/v1/atmosphere?alt_m=%.17g&lat_deg=%.17g&lon_deg=%.17g",
                     alt_m, lat_deg, lon_deg);
    if (model) snprintf(path + n, sizeof path - (size_t)n, "&model=%s", model);
    int rc = get(c, path);
    if (rc) return rc;
    if (number(c->body, "temperature_K", &out->temperature_K) ||
        number(c->body, "pressure_Pa", &out->pressure_Pa) ||
        number(c->body, "density_kg_m3", &out->density_kg_m3) ||
        number(c->body, "speed_of_sound_m_s", &out->speed_of_sound_m_s)) {
        snprintf(c->error, sizeof c->error, "unexpected answer: %.200s", c->body);
        return -1;
    }
    return 0;
}

int envc_gravity_at(envc_client *c, const char *model, const double r[3], double g[3]) {
    char path[512];
    int n = snprintf(path, sizeof path, "/v1/gravity?r_ecef_m=%.17g,%.17g,%.17g", r[0], r[1],
                     r[2]);
    if (model) snprintf(path + n, sizeof path - (size_t)n, "&model=%s", model);
    int rc = get(c, path);
    if (rc) return rc;
    if (vector3(c->body, "acceleration_m_s2", g)) {
        snprintf(c->error, sizeof c->error, "unexpected answer: %.200s", c->body);
        return -1;
    }
    return 0;
}

int envc_geodetic(envc_client *c, const double r[3], double *lat, double *lon, double *alt) {
    char path[512];
    snprintf(path, sizeof path, "/v1/geodesy/ecef-to-geodetic?r_ecef_m=%.17g,%.17g,%.17g",
             r[0], r[1], r[2]);
    int rc = get(c, path);
    if (rc) return rc;
    if (number(c->body, "lat_deg", lat) || number(c->body, "lon_deg", lon) ||
        number(c->body, "alt_m", alt)) {
        snprintf(c->error, sizeof c->error, "unexpected answer: %.200s", c->body);
        return -1;
    }
    return 0;
}
