/*
 * vmm/host/csvimport.h -- a logger's CSV file to a run (vmm convert --from csv).
 *
 * The file: a header row of column names, then one row per sample, fields separated by the
 * delimiter (default ','). RFC 4180 quoting: a field may be enclosed in double quotes (a quote
 * inside is written twice), in the header too; a delimiter inside quotes is data. A leading
 * UTF-8 byte order mark, CR LF line ends and blank lines are accepted; blanks around fields are
 * ignored. Empty fields and nan are NaN (a missing measurement); other values must be finite
 * decimal numbers. A quoted field may not span lines.
 *
 * The map "dst=src[:unit],..." renames columns and converts units: the run gets only the mapped
 * columns, in the map's order (dst named src, converted); without a map every column keeps its
 * name. Units (the source's unit; the run is SI, radians):
 *     deg  -> rad (x pi/180; also for rates: deg/s -> rad/s)    rad, s, m, m/s: unchanged
 *     knots (or kn) -> m/s (x 1852/3600)                          ms -> s (x 1/1000)
 * The run must have a `time` column, finite and strictly increasing; column names must be
 * printable ASCII without quotes, commas or blanks, unique. Errors name "file:line:column:"
 * (column: the 1-based byte position of the field in its line).
 */
#ifndef VMM_HOST_CSVIMPORT_H
#define VMM_HOST_CSVIMPORT_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include "vmm/host/err.h"
#include "vmm/host/run.h"

typedef struct vmm_csv_opts {
    char delimiter;  /* field separator: ',' (default), ';', '\t', ... (not '"', CR or LF) */
    const char *map; /* "dst=src[:unit],..." or NULL (every column under its own name) */
} vmm_csv_opts;

void vmm_csv_opts_default(vmm_csv_opts *o);

/* Parses CSV text[0..len) into run (initialised here; freed and left empty on error). name: the
 * file in messages. 0, or -1 with err. A bad map or delimiter is an error naming "--map" or
 * "--delimiter". */
int vmm_csv_import_parse(vmm_run *run, const char *text, size_t len, const char *name,
                         const vmm_csv_opts *opts, vmm_err *err);
/* Reads the file at path (vmm_read_file) and parses it. */
int vmm_csv_import(vmm_run *run, const char *path, const vmm_csv_opts *opts, vmm_err *err);

/* The factor from unit to SI (deg, rad, knots, kn, ms, s, m, m/s); -1 with err for another. */
int vmm_csv_unit_factor(double *factor, const char *unit, vmm_err *err);

#ifdef __cplusplus
}
#endif

#endif
