site_name: damperctl
site_description: Active and semi-active suspension control, from a parameter file to firmware in the loop
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
nav:
  - Home: index.md
  - User guide:
      - Guide: guide.md
      - Writing your own controller: CONTROLLERS.md
      - Exporting an FMU: FMU.md
  - Python API: api.md
  - Reference:
      - Interfaces (files, programs, LCM): INTERFACES.md
      - Reports and limits: REPORTS.md
      - Robustness sweeps: SWEEPS.md
      - Benchmark suite: SUITE.md
      - LCM tools and logs: LCM_TOOLS.md
      - Design notes: DESIGN_NOTES.md
      - Models and corrections: MODELS.md
markdown_extensions:
  - admonition
  - tables
  - toc: {permalink: true}
  - pymdownx.highlight
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [host]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
