"""Analyses over the mapping library: `hons-codegen mappings` and `hons-codegen compare` (docs/mappings.md)."""
