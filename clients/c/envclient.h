/* envclient: a small C99 client of the envcore environment service (libcurl).
 *
 * Query the atmosphere and gravity at one point over HTTP/JSON:
 *
 *   envc_client *c = envc_open("http://127.0.0.1:8000");
 *   envc_atmosphere a;  envc_atmosphere_at(c, "us76", 11000.0, 0.0, 0.0, &a);
 *   double g[3];        envc_gravity_at(c, "j2", r_ecef_m, g);
 *   envc_close(c);
 *
 * Every call returns 0 on success, or the HTTP status (or -1 for a transport error) and leaves
 * the service's error detail in envc_last_error(c). Units are SI, names as in the service.
 */
#ifndef ENVCLIENT_H
#define ENVCLIENT_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct envc_client envc_client;

typedef struct {
    double temperature_K;
    double pressure_Pa;
    double density_kg_m3;
    double speed_of_sound_m_s;
} envc_atmosphere;

envc_client *envc_open(const char *base_url);
void envc_close(envc_client *c);
void envc_set_api_key(envc_client *c, const char *key);
const char *envc_last_error(const envc_client *c);

/* Atmosphere at geometric altitude alt_m (model NULL: the environment's default). */
int envc_atmosphere_at(envc_client *c, const char *model, double alt_m, double lat_deg,
                       double lon_deg, envc_atmosphere *out);
/* Gravitational acceleration (ECEF, m/s^2) at an ECEF position (m). */
int envc_gravity_at(envc_client *c, const char *model, const double r_ecef_m[3],
                    double g_ecef_m_s2[3]);
/* Geodetic latitude/longitude (deg) and height (m) of an ECEF position. */
int envc_geodetic(envc_client *c, const double r_ecef_m[3], double *lat_deg, double *lon_deg,
                  double *alt_m);
/* GET any path (with query); the raw JSON answer is copied into buf (NUL-terminated). */
int envc_get(envc_client *c, const char *path_and_query, char *buf, size_t buflen);

#ifdef __cplusplus
}
#endif
#endif
