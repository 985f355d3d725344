# pre-commit hooks offered by this repository (docs/pre-commit.md). pre-commit passes the changed
# YAML files; each one that is a spec is checked (args: --generated DIR, default generated/).
- id: hons-codegen-check
  name: hons-codegen generate --check
  description: each spec's generated folder (generated/<stem>/) holds exactly what the spec generates
  entry: hons-codegen-precommit check
  language: python
  files: \.ya?ml$
- id: hons-codegen-verify
  name: hons-codegen verify
  description: every check the controller's guarantees rest on, for each changed spec
  entry: hons-codegen-precommit verify
  language: python
  files: \.ya?ml$
