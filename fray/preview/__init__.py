"""Live preview: a scene re-rendered on every save, shown in a browser page (`fray
preview`), a notebook (`fray.show`) or tev, progressively (`passes`)."""
