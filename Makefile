# Two commands do all setup on a fresh machine: `make demo` and `make test`.
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.stamps/ready

.PHONY: demo test setup lint bench bags colcon clean

$(STAMP): tools/bootstrap.sh requirements/*.txt msg_defs/msg/*.msg msg_defs/CMakeLists.txt setup.py setup.cfg package.xml
	./tools/bootstrap.sh
	@touch $@

setup: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/shoe-floor demo

test: $(STAMP)
	$(PY) -m pytest -q test

lint: $(STAMP)
	$(VENV)/bin/ruff check shoe_floor_ros test tools
	$(VENV)/bin/mypy

bench: $(STAMP)
	$(VENV)/bin/shoe-floor bench all

bags: $(STAMP)
	$(VENV)/bin/shoe-floor make-bags

colcon: $(STAMP)
	./tools/colcon_build.sh

clean:
	rm -rf .build build install log
