/*
 * vmm/host/io.h -- ship files (*.ship) and parameter files (*.params), interfaces.md.
 * Plain text, '#' comments, blank lines ignored, one "name value" per line.
 * Unknown names, duplicates, missing required names, NaN and text where a number belongs are
 * errors naming "file:line: field 'name': ...".
 */
#ifndef VMM_HOST_IO_H
#define VMM_HOST_IO_H

#include <stdio.h>
#include "vmm/ship.h"
#include "vmm/model.h"
#include "vmm/host/err.h"

int vmm_ship_read(vmm_ship *ship, const char *path, vmm_err *err);
int vmm_ship_write(const vmm_ship *ship, const char *path, vmm_err *err);

/* Reads "model lvmm|avmm|mavmm" then "name value [se]" lines into a model initialised for the
 * ship (fixed terms from the ship; a file value for a fixed term must agree with it). Missing
 * terms are zero. Ties are applied after reading. */
int vmm_params_read(vmm_model *model, const vmm_ship *ship, const char *path, vmm_err *err);
/* Writes every term (with se when nonzero) and the added masses; tied/fixed terms marked. */
int vmm_params_write(const vmm_model *model, const char *path, vmm_err *err);
int vmm_params_fprint(FILE *f, const vmm_model *model);

#endif
