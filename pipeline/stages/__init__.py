"""Stage functions, one module each; pipeline.registry imports every module here."""
