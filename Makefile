# The two commands of the README: `make render` and `make test`.
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: render test lint bench clean references gallery

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev]'
	touch $(STAMP)

render: $(STAMP)
	$(VENV)/bin/fray warmup showcase
	$(VENV)/bin/fray render showcase --spp 16 -o renders/showcase.exr

lint: $(STAMP)
	$(VENV)/bin/ruff check fray tests scenes bench materials

test: $(STAMP) lint
	$(VENV)/bin/pytest -q

references: $(STAMP)
	FRAY_UPDATE_REFERENCES=1 $(VENV)/bin/pytest -q tests/test_reference_images.py \
	  tests/image/test_whirl_reference.py tests/engine/test_path_renders.py

gallery: $(STAMP)
	mkdir -p renders/gallery
	for s in $$($(VENV)/bin/fray scenes | cut -d' ' -f1); do \
	  $(VENV)/bin/fray render $$s -W 400 -H 300 --spp 16 --quiet -o renders/gallery/$$s.exr || exit 1; \
	done

bench: $(STAMP)
	$(PY) bench/throughput.py

clean:
	rm -rf $(VENV) build *.egg-info
