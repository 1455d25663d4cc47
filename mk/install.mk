# mk/install.mk -- shared libraries, `make install` and `make uninstall`.
#   make shared          build/libvmm.so.V and build/libvmm_host.so.V (sonames libvmm.so.MAJOR,
#                        libvmm_host.so.MAJOR) from -fPIC objects in build/pic (the static and
#                        firmware objects stay as they are)
#   make install   PREFIX=/usr/local DESTDIR=   the vmm program, both libraries static and
#                        shared, the headers (include/vmm), the man pages, vmm.pc and
#                        vmm-host.pc, the CMake package (find_package(vmm)), the LCM types
#   make uninstall PREFIX=... DESTDIR=...      removes exactly those files
# The version is the one of include/vmm/version.h.
VMM_V_MAJOR := $(shell sed -n 's/^\#define VMM_VERSION_MAJOR \([0-9][0-9]*\).*/\1/p' include/vmm/version.h)
VMM_V_MINOR := $(shell sed -n 's/^\#define VMM_VERSION_MINOR \([0-9][0-9]*\).*/\1/p' include/vmm/version.h)
VMM_V_PATCH := $(shell sed -n 's/^\#define VMM_VERSION_PATCH \([0-9][0-9]*\).*/\1/p' include/vmm/version.h)
VMM_V := $(VMM_V_MAJOR).$(VMM_V_MINOR).$(VMM_V_PATCH)

PREFIX ?= /usr/local
DESTDIR ?=
BINDIR ?= $(PREFIX)/bin
LIBDIR ?= $(PREFIX)/lib
INCLUDEDIR ?= $(PREFIX)/include
DATADIR ?= $(PREFIX)/share
MANDIR ?= $(DATADIR)/man
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig
CMAKEDIR ?= $(LIBDIR)/cmake/vmm

# ---- shared libraries ----
PIC := $(BUILD)/pic
PIC_CORE_OBJ := $(patsubst src/%.c,$(PIC)/core/%.o,$(CORE_SRC))
# fragments append the -fPIC twins of their HOST_EXTRA_OBJ to PIC_EXTRA_OBJ (and make $(SO_HOST)
# depend on them: a rule's prerequisites are expanded when it is read)
PIC_EXTRA_OBJ :=
PIC_HOST_OBJ = $(patsubst src/host/%.c,$(PIC)/host/%.o,$(HOST_SRC)) $(PIC_EXTRA_OBJ)
SO_CORE := $(BUILD)/libvmm.so.$(VMM_V)
SO_HOST := $(BUILD)/libvmm_host.so.$(VMM_V)

.PHONY: shared install uninstall man
shared: $(SO_CORE) $(SO_HOST)

$(PIC)/core/%.o: src/%.c
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_CORE) -fPIC $(DEPFLAGS) -c $< -o $@

$(PIC)/host/%.o: src/host/%.c | $(HOST_GEN_DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) -fPIC $(DEPFLAGS) -c $< -o $@

$(SO_CORE): $(PIC_CORE_OBJ)
	$(CC) $(SANFLAGS) -shared -Wl,-soname,libvmm.so.$(VMM_V_MAJOR) -Wl,--no-undefined -o $@ $^ -lm
	ln -sf libvmm.so.$(VMM_V) $(BUILD)/libvmm.so.$(VMM_V_MAJOR)
	ln -sf libvmm.so.$(VMM_V_MAJOR) $(BUILD)/libvmm.so

$(SO_HOST): $(PIC_HOST_OBJ) $(SO_CORE)
	$(CC) $(SANFLAGS) -shared -Wl,-soname,libvmm_host.so.$(VMM_V_MAJOR) -Wl,--no-undefined -o $@ \
	    $(PIC_HOST_OBJ) $(SO_CORE) $(LDLIBS_HOST)
	ln -sf libvmm_host.so.$(VMM_V) $(BUILD)/libvmm_host.so.$(VMM_V_MAJOR)
	ln -sf libvmm_host.so.$(VMM_V_MAJOR) $(BUILD)/libvmm_host.so

# ---- man pages: vmm(1) from `vmm --help`, vmm-CMD(1) from `vmm CMD --help` ----
# The help text is kept as written (.nf: the options' columns stay aligned); no help2man needed.
VMM_CMDS := simulate predict brix filter identify select convert propeller bridge lcm-replay lcm-dump plot
MAN_PAGES := $(BUILD)/man/vmm.1 $(patsubst %,$(BUILD)/man/vmm-%.1,$(VMM_CMDS))
# $(call man_page,NAME,TITLE,HELP COMMAND): roff escapes for backslashes and leading . and '
man_page = { printf '.TH %s 1 "" "vmm %s" "User Commands"\n.SH NAME\n%s \\- %s\n.SH DESCRIPTION\n.nf\n' \
    "$(shell echo $(1) | tr a-z A-Z)" "$(VMM_V)" "$(1)" "$(2)"; \
    $(3) | sed -e 's/\\/\\e/g' -e "s/^\([.']\)/\\\\\&\1/"; \
    printf '.fi\n.SH "SEE ALSO"\n%s\n' "$(if $(filter vmm,$(1)),vmm-simulate(1) ... vmm-plot(1): one page per command,vmm(1))"; }
man: $(MAN_PAGES)
$(BUILD)/man/vmm.1: $(BUILD)/vmm
	@mkdir -p $(@D)
	$(call man_page,vmm,identify ship manoeuvring models from trajectories and predict manoeuvres,$(BUILD)/vmm --help) > $@.tmp && mv $@.tmp $@
$(BUILD)/man/vmm-%.1: $(BUILD)/vmm
	@mkdir -p $(@D)
	$(call man_page,vmm-$*,the vmm $* command,$(BUILD)/vmm $* --help) > $@.tmp && mv $@.tmp $@

# ---- install / uninstall ----
# Fragments may add files: INSTALL_DEPS (prerequisites), INSTALL_EXTRA_CMDS (recipe lines, one
# per $(newline)-free shell command list), INSTALL_EXTRA_FILES (installed paths below DESTDIR, for
# uninstall), INSTALL_EXTRA_DIRS (directories uninstall removes when empty).
INSTALL_DEPS ?=
INSTALL_EXTRA_FILES ?=
INSTALL_EXTRA_DIRS ?=
HDR_CORE := $(sort $(wildcard include/vmm/*.h))
HDR_HOST := $(sort $(wildcard include/vmm/host/*.h))
LCM_C_HDR = $(patsubst lcm_types/%.lcm,$(BUILD)/gen/vmm_%.h,$(LCM_TYPES))
INSTALL_SUBST = sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@LIBDIR@|$(LIBDIR)|g' \
    -e 's|@INCLUDEDIR@|$(INCLUDEDIR)|g' -e 's|@BINDIR@|$(BINDIR)|g' -e 's|@VERSION@|$(VMM_V)|g' \
    -e 's|@MAJOR@|$(VMM_V_MAJOR)|g' -e 's|@REALDEF@|$(if $(REALDEF), $(REALDEF))|g' -e 's|@MINOR@|$(VMM_V_MINOR)|g' -e 's|@REALDEF_NAME@|$(patsubst -D%,%,$(REALDEF))|g'
D := $(DESTDIR)
INSTALLED_FILES = $(D)$(BINDIR)/vmm \
    $(foreach l,libvmm libvmm_host,$(D)$(LIBDIR)/$(l).a $(D)$(LIBDIR)/$(l).so.$(VMM_V) \
        $(D)$(LIBDIR)/$(l).so.$(VMM_V_MAJOR) $(D)$(LIBDIR)/$(l).so) \
    $(patsubst include/%,$(D)$(INCLUDEDIR)/%,$(HDR_CORE) $(HDR_HOST)) \
    $(patsubst $(BUILD)/gen/%,$(D)$(INCLUDEDIR)/vmm/lcm/%,$(LCM_C_HDR)) \
    $(patsubst $(BUILD)/man/%,$(D)$(MANDIR)/man1/%,$(MAN_PAGES)) \
    $(D)$(PKGCONFIGDIR)/vmm.pc $(D)$(PKGCONFIGDIR)/vmm-host.pc \
    $(D)$(CMAKEDIR)/vmmConfig.cmake $(D)$(CMAKEDIR)/vmmConfigVersion.cmake \
    $(INSTALL_EXTRA_FILES)
INSTALLED_DIRS = $(INSTALL_EXTRA_DIRS) $(D)$(INCLUDEDIR)/vmm/lcm $(D)$(INCLUDEDIR)/vmm/host \
    $(D)$(INCLUDEDIR)/vmm $(D)$(CMAKEDIR) $(D)$(LIBDIR)/cmake $(D)$(PKGCONFIGDIR)

install: all shared man $(INSTALL_DEPS)
	install -d $(D)$(BINDIR) $(D)$(LIBDIR) $(D)$(INCLUDEDIR)/vmm/host $(D)$(INCLUDEDIR)/vmm/lcm \
	    $(D)$(MANDIR)/man1 $(D)$(PKGCONFIGDIR) $(D)$(CMAKEDIR)
	install -m 755 $(BUILD)/vmm $(D)$(BINDIR)/vmm
	install -m 644 $(BUILD)/libvmm.a $(BUILD)/libvmm_host.a $(D)$(LIBDIR)/
	install -m 755 $(SO_CORE) $(SO_HOST) $(D)$(LIBDIR)/
	for l in libvmm libvmm_host; do \
	  ln -sf $$l.so.$(VMM_V) $(D)$(LIBDIR)/$$l.so.$(VMM_V_MAJOR) && \
	  ln -sf $$l.so.$(VMM_V_MAJOR) $(D)$(LIBDIR)/$$l.so || exit 1; done
	install -m 644 $(HDR_CORE) $(D)$(INCLUDEDIR)/vmm/
	install -m 644 $(HDR_HOST) $(D)$(INCLUDEDIR)/vmm/host/
	install -m 644 $(LCM_C_HDR) $(D)$(INCLUDEDIR)/vmm/lcm/
	install -m 644 $(MAN_PAGES) $(D)$(MANDIR)/man1/
	$(INSTALL_SUBST) pkgconfig/vmm.pc.in > $(D)$(PKGCONFIGDIR)/vmm.pc
	$(INSTALL_SUBST) pkgconfig/vmm-host.pc.in > $(D)$(PKGCONFIGDIR)/vmm-host.pc
	$(INSTALL_SUBST) cmake/vmmConfig.cmake.in > $(D)$(CMAKEDIR)/vmmConfig.cmake
	$(INSTALL_SUBST) cmake/vmmConfigVersion.cmake.in > $(D)$(CMAKEDIR)/vmmConfigVersion.cmake
	$(INSTALL_EXTRA_CMDS)

uninstall:
	rm -f $(INSTALLED_FILES)
	-rmdir $(INSTALLED_DIRS) 2>/dev/null; true

# the install test (tests/test_install.sh): make install into a temporary prefix, C and C++
# consumers through pkg-config and CMake; in this tree's suite (not the sanitizer tree's)
ifneq ($(SAN),1)
TEST_EXTRA += $(BUILD)/tests/test_install
endif
$(BUILD)/tests/test_install: tests/test_install.sh all shared man $(INSTALL_DEPS)
	@mkdir -p $(@D)
	cp tests/test_install.sh $@ && chmod +x $@
