/* src/host/version.c -- vmm_version(): the macros of vmm/version.h and, when built from git,
 * `git describe` (VMM_GIT_DESCRIBE of the generated vmm_git.h, mk/install.mk). */
#include "vmm/host/version.h"
#include "vmm/version.h"
#include "vmm_git.h"

const char *vmm_version(void)
{
    return sizeof VMM_GIT_DESCRIBE > 1 ? VMM_VERSION_STRING " (git " VMM_GIT_DESCRIBE ")"
                                       : VMM_VERSION_STRING;
}

const char *vmm_version_git(void)
{
    return VMM_GIT_DESCRIBE;
}
