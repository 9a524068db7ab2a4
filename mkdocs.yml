site_name: rotorjax
site_description: A differentiable rotordynamics engine on JAX
repo_url: https://github.com/rotorjax/rotorjax
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  make_notebooks.py
  execute_notebooks.py
  build.sh
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocs-jupyter:
      execute: false
      include_source: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: ["."]
          options:
            docstring_style: numpy
            docstring_options:
              warn_unknown_params: false     # pytree dataclasses are built by __new__(*args, **kwargs)
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            show_signature_annotations: false
            merge_init_into_class: true
            filters: ["!^_"]
nav:
  - Getting started: index.md
  - Model format: model_format.md
  - Command line: cli.md
  - User guide:
      - Modal analysis and Campbell diagrams: guide/modal_campbell.md
      - Critical speeds and stability: guide/critical_stability.md
      - Forced response and API 684: guide/forced_api684.md
      - Transients and nonlinear bearings: guide/transients.md
      - Moving base: guide/moving_base.md
      - Dual rotors: guide/dual_rotors.md
      - Design and identification: guide/design_identification.md
      - Progress meters: guide/progress.md
      - Uncertainty quantification: uq.md
  - Notebooks:
      - Getting started: notebooks/getting_started.ipynb
      - Forced response: notebooks/forced_response.ipynb
      - Transients: notebooks/transients.ipynb
      - Diameter optimisation: notebooks/diameter_optimisation.ipynb
      - Identification: notebooks/identification.ipynb
      - Seismic response: notebooks/seismic.ipynb
      - Manoeuvres: notebooks/manoeuvre.ipynb
  - Coming from ROSS: ross.md
  - Validation: validation.md
  - Seed cases: seed_cases.md
  - Benchmarks: benchmarks.md
  - API reference:
      - Model: api/model.md
      - Analyses: api/analysis.md
      - Forces: api/forces.md
      - Design and industry checks: api/design.md
      - Plots, signals, progress, I/O: api/tools.md
