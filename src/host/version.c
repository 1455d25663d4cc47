/* src/host/version.c -- vmm_version(): the macros of vmm/version.h and, when built from git,
 * `git describe` (VMM_GIT_DESCRIBE of the generated vmm_git.h, mk/install.mk). */
#include "vmm/host/version.h"
#include "vmm/version.h"
/* The Makefile generates vmm_git.h (build/gen); other builds (the Python package) have none. */
#if defined(__has_include)
#if __has_include("vmm_git.h")
#include "vmm_git.h"
#endif
#endif
#ifndef VMM_GIT_DESCRIBE
#define VMM_GIT_DESCRIBE ""
#endif

const char *vmm_version(void)
{
    return sizeof VMM_GIT_DESCRIBE > 1 ? VMM_VERSION_STRING " (git " VMM_GIT_DESCRIBE ")"
                                       : VMM_VERSION_STRING;
}

const char *vmm_version_git(void)
{
    return VMM_GIT_DESCRIBE;
}
