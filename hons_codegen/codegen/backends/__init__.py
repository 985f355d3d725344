"""One folder per target language: its printer, its statement writer, its templates, its runtime."""
