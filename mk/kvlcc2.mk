# mk/kvlcc2.mk -- the KVLCC2 HSVA model tests.
#
#   make kvlcc2   converts the 13 HSVA runs of $(KVLCC2_DATA) into $(BUILD)/kvlcc2/*.csv
#                 (vmm convert --from hsva), then $(BUILD)/kvlcc2_job: the propeller model
#                 (K_T from the open-water curve, wake from the smoothed runs), the MAVMM with
#                 predicted thrust (training = 12 runs, validation = Z_35_05, final = all 13),
#                 the validation RMSE, turning circles and zigzags under the prediction
#                 conditions KVLCC2_PREDICT below (printed with them); writes
#                 $(BUILD)/kvlcc2/mavmm.params and $(BUILD)/kvlcc2/kvlcc2.ship (and train_*).
#                 Then scripts/kvlcc2_best.sh: captive-force errors of every model (captive
#                 tests of $(KVLCC2_CAPTIVE)), $(BUILD)/kvlcc2/best.params (docs/kvlcc2-study.md:
#                 the hybrid output error of the cross-flow model with N_rdeltadelta and the
#                 even terms Yrr Nrr Yvv Nvv and the cubic Yrrr Nrrr, heading weight 5, captive weight 30 in its
#                 objective), the 35 deg circles' spread across candidate
#                 procedures and the pull-out check of course stability (scripts/kvlcc2_pullout.sh).
#                 Stops with a message and status 1 when the data directory is absent.
# The data are vendored in data/kvlcc2/hsva (data/kvlcc2/README.md: source and terms);
# KVLCC2_DATA=DIR reads another copy. $(BUILD)/kvlcc2 is build output.
# The one-ship job (tools/kvlcc2/kvlcc2.c, kvlcc2.h) is not part of libvmm_host.a: the job's
# driver and test_kvlcc2 link its object directly.

KVLCC2_DATA ?= data/kvlcc2/hsva
KVLCC2_CAPTIVE ?= data/kvlcc2/captive
KVLCC2_OUT := $(BUILD)/kvlcc2
KVLCC2_RUNS := Z_05_01 Z_10_01 Z_10_05 Z_10_10_P Z_10_10_S Z_15_01 Z_15_05 Z_20_05 \
               Z_20_10_P Z_20_10_S Z_25_05 Z_30_05 Z_35_05

KVLCC2_OBJ := $(BUILD)/tools/kvlcc2/kvlcc2.o

# The prediction conditions of the KVLCC2 turning circles and zigzags, the same for make kvlcc2
# (the job, scripts/kvlcc2_best.sh) and make report (scripts/report.sh, mk/report.mk); each prints
# them beside its predictions. KVLCC2_SPEED=... etc. on the command line change both.
KVLCC2_SPEED ?= 1.18
KVLCC2_REV ?= 10.3
KVLCC2_RUDDER_RATE ?= 16
KVLCC2_INTEGRATOR ?= cvode
KVLCC2_PREDICT = --speed $(KVLCC2_SPEED) --rev $(KVLCC2_REV) --rudder-rate $(KVLCC2_RUDDER_RATE) \
                 --integrator $(KVLCC2_INTEGRATOR)

$(BUILD)/kvlcc2_job: $(BUILD)/tools/kvlcc2/kvlcc2_job.o $(KVLCC2_OBJ) $(BUILD)/libvmm_host.a $(BUILD)/libvmm.a
	@mkdir -p $(@D)
	$(CC) $(SANFLAGS) -o $@ $(BUILD)/tools/kvlcc2/kvlcc2_job.o $(KVLCC2_OBJ) $(BUILD)/libvmm_host.a \
	    $(BUILD)/libvmm.a $(LDLIBS_HOST)

# test_kvlcc2 calls the job (vmm_kvlcc2_run) in-process
TEST_CFLAGS_test_kvlcc2 := -Itools/kvlcc2
TEST_OBJ_test_kvlcc2 := $(KVLCC2_OBJ)
$(BUILD)/tests/test_kvlcc2: $(KVLCC2_OBJ)

.PHONY: kvlcc2
kvlcc2: $(BUILD)/vmm $(BUILD)/kvlcc2_job
	@if [ ! -f "$(KVLCC2_DATA)/HSVA_CPMC_KVLCC2_Z_35_05.dat" ] || \
	    [ ! -f "$(KVLCC2_DATA)/open_water_characteristics.csv" ]; then \
	    echo "make kvlcc2: the KVLCC2 HSVA data are not in $(KVLCC2_DATA) (HSVA_CPMC_KVLCC2_*.dat," \
	         "open_water_characteristics.csv); set KVLCC2_DATA=DIR. Nothing done." >&2; exit 1; fi
	@mkdir -p $(KVLCC2_OUT)
	@start=$$(date +%s.%N); \
	for r in $(KVLCC2_RUNS); do \
	    $(BUILD)/vmm convert --from hsva "$(KVLCC2_DATA)/HSVA_CPMC_KVLCC2_$$r.dat" --out $(KVLCC2_OUT)/$$r.csv \
	        || exit 1; \
	done; \
	$(BUILD)/kvlcc2_job --data "$(KVLCC2_DATA)" --runs $(KVLCC2_OUT) --out $(KVLCC2_OUT) $(KVLCC2_PREDICT) \
	    || exit 1; \
	VMM=$(BUILD)/vmm VMM_KVLCC2_PREDICT="$(KVLCC2_PREDICT)" scripts/kvlcc2_best.sh $(KVLCC2_OUT) "$(KVLCC2_CAPTIVE)" || exit 1; \
	end=$$(date +%s.%N); \
	awk -v a=$$start -v b=$$end 'BEGIN { printf "make kvlcc2: %.2f s wall clock (conversion included)\n", b - a }'
