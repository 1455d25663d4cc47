# mk/float.mk -- float build support.
#
# `make check REAL=float` (the Makefile) builds everything in build/float with
# -DVMM_REAL_FLOAT; tests pick float tolerances with VMM_TOL() (tests/testutil.h).
#
# test_float compares the float and the double core inside one binary. Two cores cannot be
# linked side by side (same vmm_* names, different vmm_real), so each copy -- src/*.c, the
# firmware's wPCC system and tests/float_driver.c, compiled at one precision -- is partially
# linked (ld -r) into one object whose symbols are all made local except the driver's entry
# points (objcopy --keep-global-symbol). Undefined references (libm, memcpy, the sanitizer
# runtime) stay undefined and resolve normally. The rule does not depend on REAL.

OBJCOPY ?= objcopy
FCMP := $(BUILD)/fcmp
FCMP_CFLAGS = $(WARN_CORE) $(OPT) $(SANFLAGS) -Iinclude -Iexamples/firmware -Itests $(EXTRA_CFLAGS)
FCMP_NAMES := $(patsubst src/%.c,%,$(CORE_SRC)) fw_wpcc float_driver
# reached only through the drv_%.o pattern: keep them, or make deletes and rebuilds them each time
.SECONDARY: $(foreach p,float double,$(foreach n,$(FCMP_NAMES),$(FCMP)/$(p)/$(n).o))

$(FCMP)/float/%.o: src/%.c
	@mkdir -p $(@D)
	$(CC) $(FCMP_CFLAGS) $(DEPFLAGS) -DVMM_REAL_FLOAT -c $< -o $@
$(FCMP)/double/%.o: src/%.c
	@mkdir -p $(@D)
	$(CC) $(FCMP_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(FCMP)/float/fw_wpcc.o: examples/firmware/wpcc.c
	@mkdir -p $(@D)
	$(CC) $(FCMP_CFLAGS) $(DEPFLAGS) -DVMM_REAL_FLOAT -c $< -o $@
$(FCMP)/double/fw_wpcc.o: examples/firmware/wpcc.c
	@mkdir -p $(@D)
	$(CC) $(FCMP_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(FCMP)/float/float_driver.o: tests/float_driver.c
	@mkdir -p $(@D)
	$(CC) $(FCMP_CFLAGS) $(DEPFLAGS) -DVMM_REAL_FLOAT -DFDRV_PREFIX=vmm_fdrv_float -c $< -o $@
$(FCMP)/double/float_driver.o: tests/float_driver.c
	@mkdir -p $(@D)
	$(CC) $(FCMP_CFLAGS) $(DEPFLAGS) -DFDRV_PREFIX=vmm_fdrv_double -c $< -o $@

# In the double tree the double copy's core objects are the tree's own ($(BUILD)/core: the same
# compiler, flags and sources; FCMP_CFLAGS only adds include directories that src/*.c do not
# use), so only the firmware system and the driver are compiled again.
ifeq ($(REALDEF),)
FCMP_OBJ_double := $(CORE_OBJ) $(FCMP)/double/fw_wpcc.o $(FCMP)/double/float_driver.o
else
FCMP_OBJ_double := $(foreach n,$(FCMP_NAMES),$(FCMP)/double/$(n).o)
endif
FCMP_OBJ_float := $(foreach n,$(FCMP_NAMES),$(FCMP)/float/$(n).o)
$(FCMP)/drv_float.o: $(FCMP_OBJ_float)
$(FCMP)/drv_double.o: $(FCMP_OBJ_double)
$(FCMP)/drv_%.o:
	$(LD) -r -o $@.tmp $^
	$(OBJCOPY) --keep-global-symbol=vmm_fdrv_$*_simulate --keep-global-symbol=vmm_fdrv_$*_filter $@.tmp $@
	@rm -f $@.tmp

$(BUILD)/tests/test_float: tests/test_float.c $(FCMP)/drv_float.o $(FCMP)/drv_double.o \
                           $(BUILD)/tests/testutil.o $(BUILD)/libvmm_host.a $(BUILD)/libvmm.a
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) $(DEPFLAGS) -Itests -o $@ $< $(FCMP)/drv_float.o $(FCMP)/drv_double.o \
	    $(BUILD)/tests/testutil.o $(BUILD)/libvmm_host.a $(BUILD)/libvmm.a -lcmocka $(LDLIBS_HOST)

.PHONY: check-float
check-float:
	@$(MAKE) --no-print-directory REAL=float check
