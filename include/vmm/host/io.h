/*
 * vmm/host/io.h -- ship files (*.ship) and parameter files (*.params), interfaces.md.
 * Plain text, '#' comments, blank lines ignored, one "name value" per line.
 * Unknown names, duplicates, missing required names, NaN and text where a number belongs are
 * errors naming "file:line: field 'name': ...".
 */
#ifndef VMM_HOST_IO_H
#define VMM_HOST_IO_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stdio.h>
#include "vmm/ship.h"
#include "vmm/model.h"
#include "vmm/system.h"
#include "vmm/host/err.h"

int vmm_ship_read(vmm_ship *ship, const char *path, vmm_err *err);
int vmm_ship_write(const vmm_ship *ship, const char *path, vmm_err *err);
/* Parses ship-file text held in memory (used by the reader and the fuzz target); name is used in
 * messages. Required: L B T CB volume m I_z x_G rho n_prop D x_p x_r w_p0 tdf lambda speed
 * rudder_rate (L B T CB volume m I_z rho D lambda speed rudder_rate > 0, n_prop a whole number
 * 1..64, 0 <= w_p0, tdf < 1, x_r != 0). kt0 kt1 kt2 wake_c1_pos..wake_c4_pos
 * wake_c1_neg..wake_c4_neg are all or none; all present sets has_propeller = 1. The rudder_*
 * inflow fields are optional (vmm_ship_rudder_defaults); when the text gives one of them the
 * ship must pass vmm_ship_rudder_check (the error at the named field's line), when it gives
 * none the defaults are not checked here (a rudder term checks them). */
/* Sets the rudder-inflow fields of a ship (vmm/ship.h; the ship files' defaults) to the
 * published KVLCC2 values (Yasukawa & Yoshimura 2015, the KVLCC2's table): eps 1.09, kappa 0.50,
 * eta 0.626, gamma_p 0.640, gamma_m 0.395, l_R' -0.710, a_H 0.312, x_H' -0.464. Other fields
 * untouched. 0, or -1 for a NULL ship. */
int vmm_ship_rudder_defaults(vmm_ship *ship);
/* Why vmm_ship_rudder_check refuses ship, as the ship files' messages say it ("field
 * 'rudder_eps': out of range (...): -1", "field 'rudder_x_H': x_r' + a_H x_H' = ..."), into
 * buf[size] (size > 0), *field (may be NULL) the field's name (static string). 0 and buf "" when
 * the ship passes, -1 otherwise (and for a NULL ship or buf). */
int vmm_ship_rudder_problem(char *buf, size_t size, const vmm_ship *ship, const char **field);
int vmm_ship_parse(vmm_ship *ship, const char *text, size_t len, const char *name, vmm_err *err);
/* Writes the ship in ship-file syntax (%.17g, a comment per value). */
int vmm_ship_fprint(FILE *f, const vmm_ship *ship);

/* Reads "model lvmm|avmm|mavmm|custom" then "name value [se]" lines into a model initialised for
 * the ship (fixed terms from the ship; a file value for a fixed term must agree with it). Missing
 * terms are zero. Ties are applied after reading. A custom model names its terms, in evaluation
 * order, on one or more "terms NAME NAME ..." lines after the model line (and an optional
 * "ties" line) and before any value: catalogue terms only (vmm/model.h), each once; a value
 * line for a term not named is an error. Errors "file:line:column: field 'NAME': ...". */
int vmm_params_read(vmm_model *model, const vmm_ship *ship, const char *path, vmm_err *err);
/* Plausibility of a parameter file (README, "Bad input"): every coefficient and added mass
 * |c| < VMM_PARAMS_COEF_MAX in prime units; the effective masses positive: m' - Xudot' > 0 and
 * the sway-yaw mass matrix [[m' - Yvdot', m' x_G' - Yrdot'], [m' x_G' - Nvdot', I_z' - Nrdot']]
 * with a positive diagonal and a positive determinant. Errors name the line and field. */
#define VMM_PARAMS_COEF_MAX 1e3
/* Parses parameter-file text held in memory; name is used in messages. A tied Y term given in
 * the text must agree with N / x_r' (the rudder term: N (1 + a_H) / (x_r' + a_H x_H')) (relative
 * 1e-9; 1e-5 in the float build), a fixed term with
 * the ship's value, or it is an error. */
int vmm_params_parse(vmm_model *model, const vmm_ship *ship, const char *text, size_t len, const char *name,
                     vmm_err *err);
/* Writes every term (with se when nonzero) and the added masses; tied/fixed terms marked; a
 * custom model's "terms" lines first (absent Y/N terms are not written). */
int vmm_params_write(const vmm_model *model, const char *path, vmm_err *err);

/* Where a model came from: comment lines at the top of its parameter file. */
typedef struct vmm_provenance {
    const char *ship;        /* the ship file */
    const char *const *runs; /* nruns run files (may be 0) */
    size_t nruns;
    const char *procedure;    /* the command and its options, e.g. "vmm identify --model mavmm" */
    vmm_thrust_source thrust; /* how the thrust was obtained: given or from rev */
    const char *version;      /* the writer's version, e.g. vmm_version(); NULL: VMM_VERSION_STRING */
} vmm_provenance;
/* vmm_params_write with prov (NULL: none) first, as comments:
 *   # vmm VERSION            (prov->version, or VMM_VERSION_STRING of vmm/version.h)
 *   # date: 2026-01-31T12:00:00Z   (UTC, ISO 8601; SOURCE_DATE_EPOCH when set)
 *   # ship: FILE
 *   # runs: FILE FILE ...
 *   # procedure: ...
 *   # thrust: given | from-rev
 * vmm_params_thrust_provenance reads the last line back. */
int vmm_params_write_prov(const vmm_model *model, const vmm_provenance *prov, const char *path, vmm_err *err);
int vmm_provenance_fprint(FILE *f, const vmm_provenance *prov);
/* The thrust mode recorded in a parameter file: 0 given, 1 from rev, -1 not recorded (or the
 * file cannot be read: no error, the caller reads the file itself). */
int vmm_params_thrust_provenance(const char *path);
int vmm_params_fprint(FILE *f, const vmm_model *model);
/* The next item of a name list (names separated by blanks, tabs or commas, as --terms,
 * --add-terms and --oem-free-masses take them): skips the separators at *p, sets *item to the
 * name's first character, returns its length (0: the list has no more items) and leaves *p just
 * after the name. The list is not modified. */
size_t vmm_list_next(const char **p, const char **item);
/* vmm_list_next, the item also copied into name[size] with its NUL when it fits (length < size;
 * otherwise name is "": the caller says the item is too long, quoting it from *item). Returns the
 * item's length, 0 when the list has no more items. */
size_t vmm_list_next_name(char *name, size_t size, const char **p, const char **item);
/* Adds the catalogue terms of a list ("Yvvv,Nvvv" or blank separated) to model with
 * vmm_model_add_term (the model becomes custom). Errors "WHAT: item I: field 'NAME': ..." for
 * an unknown term, one not in the catalogue, or one named twice; what names the source
 * ("option --terms"). */
int vmm_model_add_term_list(vmm_model *model, const vmm_ship *ship, const char *list, const char *what,
                            vmm_err *err);

#ifdef __cplusplus
}
#endif

#endif
