# mk/report.mk -- `make report`: build/report/index.html (scripts/report.sh) for the demo data
# (data/wpcc_sim) and, when ../shared/data/kvlcc2_hsva is present, the KVLCC2 model tests.
# Parts that cannot be built are listed in the report with the reason; see README "Plots and report".
.PHONY: report
report: $(BUILD)/vmm
	@sh scripts/report.sh $(BUILD)/vmm $(BUILD)/report
