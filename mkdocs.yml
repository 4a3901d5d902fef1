site_name: poe2dh
site_description: Exact conversion between product-of-exponentials and general Denavit-Hartenberg robot models, verified against Pinocchio
repo_url: https://github.com/poe2dh/poe2dh
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
hooks:
  - scripts/docs_screenshots.py
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - In a notebook: notebook.md
  - Conventions: conventions.md
  - File formats: formats.md
  - Numerics and the error bound: numerics.md
  - Calibration: calibration.md
  - Interactive pages: interactive.md
  - Commands: commands.md
  - Architecture: architecture.md
  - Python API:
      - poe2dh: api/index.md
      - core: api/core.md
      - conversion: api/conversion.md
      - textio: api/textio.md
      - sandbox: api/sandbox.md
      - formats: api/formats.md
      - io: api/io.md
      - checks: api/checks.md
      - calibration: api/calibration.md
      - views: api/views.md
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
