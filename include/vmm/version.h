/* vmm/version.h -- the version of the vmm library and tools (semantic versioning: the major
 * number changes with incompatible API changes). Macros only; C99. */
#ifndef VMM_VERSION_H
#define VMM_VERSION_H

#ifdef __cplusplus
extern "C" {
#endif

#define VMM_VERSION_MAJOR 0
#define VMM_VERSION_MINOR 9
#define VMM_VERSION_PATCH 0

#define VMM_VERSION_STR_(x) #x
#define VMM_VERSION_STR(x)  VMM_VERSION_STR_(x)
/* "MAJOR.MINOR.PATCH", e.g. "0.9.0" */
#define VMM_VERSION_STRING                                                                                   \
    VMM_VERSION_STR(VMM_VERSION_MAJOR)                                                                       \
    "." VMM_VERSION_STR(VMM_VERSION_MINOR) "." VMM_VERSION_STR(VMM_VERSION_PATCH)
/* one number for comparisons: MAJOR * 10000 + MINOR * 100 + PATCH */
#define VMM_VERSION_NUMBER (VMM_VERSION_MAJOR * 10000 + VMM_VERSION_MINOR * 100 + VMM_VERSION_PATCH)

#ifdef __cplusplus
}
#endif

#endif
