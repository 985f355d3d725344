# Verify a hons-codegen controller spec on every push and pull request, and check that the
# generated code committed next to it is exactly what the spec generates (no drift).
# Copy to .github/workflows/verify.yml in the repository that holds the spec, then set SPEC,
# GENERATED (the committed output folder) and HONS_CODEGEN: a pip requirement for the tool, best
# pinned to the tag the code was generated with (NAME_manifest.json records the version, and a
# different version shows up as drift), e.g. a git URL with @TAG, a wheel file or a path.
#
# The job fails when any check fails (exit 1) or the spec is bad (exit 2). Results that hold
# only on a stated set are warnings in the report. --strict would fail on those too; the
# paper's step (68) holds only on a bounded set for every r2 > 1, so with --strict this job
# fails for every spec until the settling-time argument is repaired (docs/verify.md, "In CI").
name: verify controller spec

on:
  push:
  pull_request:

env:
  SPEC: spec.yaml
  GENERATED: generated/controller   # hons-codegen generate "$SPEC" -o "$GENERATED", committed
  HONS_CODEGEN: "hons-codegen @ git+https://github.com/YOUR-ORG/hons-codegen.git@main"
  HONS_CODEGEN_CACHE: "off"   # derive and prove everything afresh: no result of an earlier run is read

jobs:
  verify:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4

      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"

      - name: Install hons-codegen
        # any job with Python >= 3.10 and pip: the tool has no system dependencies besides a C
        # compiler for the checks that build the generated C
        run: |
          python -m pip install --upgrade pip
          python -m pip install "$HONS_CODEGEN"
          hons-codegen --version
          cc --version | head -1   # impl.c-law compiles the generated C; without a compiler it is "not run"

      - name: Drift check (the committed generated code is what the spec generates)
        # writes nothing; exit 1 names each file that differs (edited by hand, missing, stale, or
        # generated from another spec, version or options) and -v prints a unified diff of each.
        # Fix: hons-codegen generate "$SPEC" -o "$GENERATED" (with the same --real / --caller-signals)
        run: hons-codegen generate "$SPEC" -o "$GENERATED" --check -v

      - name: Verify the spec (every derivation step, the spec over the horizon, the generated code)
        run: hons-codegen verify "$SPEC" --junit report.xml --json report.json
        # run: hons-codegen verify "$SPEC" --junit report.xml --json report.json --strict

      - name: Upload the reports
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: hons-codegen-verify
          path: |
            report.xml
            report.json

      - name: Show the JUnit report in the checks tab
        if: always()
        uses: mikepenz/action-junit-report@v4
        with:
          report_paths: report.xml
          check_name: hons-codegen verify
