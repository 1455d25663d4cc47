// tests/lcm/decode_log.cpp LOG -- prints every vmm.filtered_state_t of an LCM log (channel
// VMM_STATE): time [s] = utime / 1e6, x[0..5], nis, status; read with liblcm's event log,
// decoded by the lcm-gen C++ type (vmm/filtered_state_t.hpp).
#include <cstdio>
#include <cstring>

#include <lcm/eventlog.h>

#include "vmm/filtered_state_t.hpp"

int main(int argc, char **argv)
{
    if (argc < 2) return 2;
    lcm_eventlog_t *log = lcm_eventlog_create(argv[1], "r");
    if (!log) return 1;
    int rc = 0;
    lcm_eventlog_event_t *ev;
    while ((ev = lcm_eventlog_read_next_event(log)) != nullptr) {
        if (std::strcmp(ev->channel, "VMM_STATE") == 0) {
            vmm::filtered_state_t m;
            if (m.decode(ev->data, 0, ev->datalen) < 0) rc = 1;
            std::printf("%.17g", (double)m.utime / 1e6);
            for (double v : m.x) std::printf(" %.17g", v);
            std::printf(" %.17g %d\n", m.nis, (int)m.status);
        }
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(log);
    return rc;
}
