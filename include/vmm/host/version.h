/* vmm/host/version.h -- the version of the library as built (libvmm_host). */
#ifndef VMM_HOST_VERSION_H
#define VMM_HOST_VERSION_H

#ifdef __cplusplus
extern "C" {
#endif

/* The version string of the library this program runs with: "MAJOR.MINOR.PATCH" of
 * vmm/version.h, followed by " (git DESCRIBE)" when it was built from a git checkout (the
 * output of `git describe --tags --always --dirty` at build time), e.g. "0.9.0 (git 1d985c9)".
 * A static string; never NULL. Compare VMM_VERSION_STRING (the headers' version). */
const char *vmm_version(void);

/* The git description alone ("" when not built from git). A static string; never NULL. */
const char *vmm_version_git(void);

#ifdef __cplusplus
}
#endif

#endif
