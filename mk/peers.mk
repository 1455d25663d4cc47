# mk/peers.mk -- `make bench-peers`: the EKF + RTS pipeline against a numpy implementation of the
# same filter and smoother on the same run (bench/peers/). Needs python3 with venv and
# network access to PyPI on first use (numpy goes into bench/peers/.venv); never run by make check.
.PHONY: bench-peers
bench-peers: $(BUILD)/vmm $(BUILD)/bench/bench_ekf
	@sh bench/peers/run.sh $(BUILD)
