/* envquery URL [alt_m lat_deg lon_deg]: the atmosphere (us76) and gravity (j2) at a point,
 * printed as key=value lines (%.17g), and one documented error. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "envclient.h"

int main(int argc, char **argv) {
    const char *url = argc > 1 ? argv[1] : "http://127.0.0.1:8000";
    double alt = argc > 2 ? atof(argv[2]) : 11000.0;
    double lat = argc > 3 ? atof(argv[3]) : 45.0;
    double lon = argc > 4 ? atof(argv[4]) : 7.0;
    envc_client *c = envc_open(url);
    if (!c) return 2;
    int failed = 0;
    double r[3], la, lo, h;
    /* ECEF of the point on WGS84 (closed form), then geodetic back from the service */
    {
        const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
        double p = lat * M_PI / 180.0, l = lon * M_PI / 180.0;
        double n = a / sqrt(1.0 - e2 * sin(p) * sin(p));
        r[0] = (n + alt) * cos(p) * cos(l);
        r[1] = (n + alt) * cos(p) * sin(l);
        r[2] = (n * (1.0 - e2) + alt) * sin(p);
    }
    int rc = envc_geodetic(c, r, &la, &lo, &h);
    if (rc == 0) printf("geodetic lat_deg=%.17g lon_deg=%.17g alt_m=%.17g\n", la, lo, h);
    else { printf("geodetic error=%d %s\n", rc, envc_last_error(c)); failed = 1; }

    envc_atmosphere at;
    rc = envc_atmosphere_at(c, "us76", alt, lat, lon, &at);
    if (rc == 0)
        printf("atmosphere temperature_K=%.17g pressure_Pa=%.17g density_kg_m3=%.17g "
               "speed_of_sound_m_s=%.17g\n", at.temperature_K, at.pressure_Pa,
               at.density_kg_m3, at.speed_of_sound_m_s);
    else printf("atmosphere error=%d %s\n", rc, envc_last_error(c));

    double g[3];
    rc = envc_gravity_at(c, "j2", r, g);
    if (rc == 0) printf("gravity r_ecef_m=%.17g,%.17g,%.17g acceleration_m_s2=%.17g,%.17g,%.17g\n",
                        r[0], r[1], r[2], g[0], g[1], g[2]);
    else printf("gravity error=%d %s\n", rc, envc_last_error(c));

    rc = envc_atmosphere_at(c, "no-such-model", alt, lat, lon, &at);
    printf("unknown-model error=%d %s\n", rc, envc_last_error(c));
    envc_close(c);
    return failed;
}
