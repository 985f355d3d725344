# The documentation site over docs/: `mkdocs build --strict -d DIR` (CI, tests/test_docs.py) or `mkdocs serve`.
site_name: hons-codegen
site_description: Symbolic design and C99/Python code generation of a constrained fixed-time fuzzy controller
docs_dir: docs
theme:
  name: mkdocs
  navigation_depth: 3
hooks:
  - docs/hooks/links.py  # links to examples/, generated/, ... outside docs/ (see the hook's docstring)
exclude_docs: |
  hooks/
validation:
  omitted_files: warn         # every page is in the nav below
  not_found: warn             # a link to a missing file or page
  absolute_links: relative_to_docs
  unrecognized_links: warn
  anchors: warn               # a link to a heading that does not exist
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
  - sane_lists  # an ordered list keeps its first number, as on GitHub
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            heading_level: 2
            filters: ["!^_"]
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true
nav:
  - Home: index.md
  - Using it:
      - The generated code: generated-code.md
      - Into a firmware build: firmware.md
      - The spec file: spec.md
      - Your own templates: templates.md
      - The Python API: api.md
      - pre-commit hooks: pre-commit.md
  - Commands:
      - In short: commands.md
      - verify: verify.md
      - simulate: simulation.md
      - robust and tune: deployment.md
      - mappings and compare: mappings.md
      - FMI: fmu.md
      - What every report holds: reports.md
  - The mathematics:
      - What is implemented: mathematics.md
      - The law in short, and the paper: paper.md
  - Quality:
      - Testing: testing.md
      - Hostile input: hostile-input.md
      - Benchmarks: benchmarks.md
      - The controllers at speed: speed.md
  - Internals:
      - Architecture: architecture.md
      - Layout and dependencies: layout.md
  - Reference:
      - hons_codegen (the public API): reference/api.md
      - The spec model and loader: reference/spec.md
      - Stage entry points: reference/stages.md
