# mk/report.mk -- `make report`: build/report/index.html (scripts/report.sh) for the demo data
# (data/wpcc_sim, made by `make data` of mk/ident.mk when that fragment is present) and the
# vendored KVLCC2 model tests (data/kvlcc2/hsva). Parts that cannot be built are
# listed in the report with the reason; see README "Plots and report". The KVLCC2 page predicts
# under the conditions of make kvlcc2 (KVLCC2_PREDICT of mk/kvlcc2.mk) and states them.
.PHONY: report
report: $(BUILD)/vmm $(if $(WPCC_SIM_RUNS),data)
	@VMM_KVLCC2_PREDICT="$(KVLCC2_PREDICT)" sh scripts/report.sh $(BUILD)/vmm $(BUILD)/report

# test_plot decodes the PNGs it renders (zlib's inflate; zlib1g-dev comes with libsuitesparse-dev)
$(BUILD)/tests/test_plot: EXTRA_LDLIBS += -lz
