# make report: install (once) and regenerate reports/REPORT.md + reports/index.html
# make test:   install (once) and run the test suite
PYTHON ?= python3
STAMP := .install-stamp

.PHONY: report quick-report test install

$(STAMP): pyproject.toml scripts/install.sh
	PYTHON=$(PYTHON) bash scripts/install.sh
	touch $(STAMP)

install: $(STAMP)

report: $(STAMP)
	$(PYTHON) -m shadebench report

quick-report: $(STAMP)
	$(PYTHON) -m shadebench report --quick

test: $(STAMP)
	$(PYTHON) -m pytest -q -n auto --dist loadgroup --durations=15
