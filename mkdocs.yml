# The pages of docs/ as a site: `pip install '.[docs]'`, then `mkdocs serve` (or `mkdocs build
# --strict`, as CI does: a broken link or a page left out fails it).
site_name: Deformable surfaces
site_description: A mass-spring simulator of deformable surfaces, after Nedel's paper
docs_dir: docs
site_dir: build/site
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - toc:
      permalink: true
hooks:
  - docs/hooks.py
exclude_docs: |
  hooks.py
nav:
  - Home: index.md
  - The model in brief: model.md
  - The live window and the modeller: live-window.md
  - Scene files: scene-files.md
  - Command line: command-line.md
  - Python API: python-api.md
  - Which integrator?:
      - Speed against error: integrators.md
      - The work-precision table: figures/work_precision.md
  - Speed: speed.md
  - Tests: tests.md
  - Layout: layout.md
