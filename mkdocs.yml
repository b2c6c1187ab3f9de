# The documentation site: `make docs` (mkdocs build --strict --site-dir site) or
# `.venv/bin/mkdocs serve`. The validation and performance pages are read from results/
# by docs/hooks.py; the tutorials' code blocks run in tests/docs/test_tutorials.py.
site_name: vivsim
site_description: Vortex-induced vibration of a spring-mounted cylinder and its active control
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

hooks:
  - docs/hooks.py

exclude_docs: |
  hooks.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: null
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
            show_if_no_docstring: true

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Scenarios: scenarios.md
  - Models:
      - Navier–Stokes: models/navier-stokes.md
      - Wake oscillator: models/wake-oscillator.md
      - Structure: models/structure.md
      - Controllers: models/controllers.md
      - Actuators: models/actuators.md
      - Environment (Gymnasium): models/environment.md
  - Conventions: conventions.md
  - Commands: commands.md
  - Output file: output.md
  - Python API: python-api.md
  - Tutorials:
      - tutorials/index.md
      - The paper's suppression table: tutorials/paper-suppression.md
      - A controller plug-in: tutorials/controller-plugin.md
      - A policy in the Gymnasium environment: tutorials/gymnasium-policy.md
      - A sweep on a Dask cluster: tutorials/dask-sweep.md
  - Validation:
      - validation/index.md
      - The report: validation/report.md
      - Controller comparison: validation/comparison.md
      - Robustness: validation/robustness.md
      - "Robustness, wide: wake oscillator": validation/robustness-wide.md
      - "Robustness, wide: Navier–Stokes": validation/robustness-wide-ns.md
      - Where each controller works: validation/control-map.md
      - Predicted against measured rejection: validation/rejection.md
      - CFL study: validation/cfl-study.md
      - The 1-DOF gap: validation/one-dof.md
      - Oscillating cylinders against OpenFOAM: validation/forced-openfoam.md
      - Navier–Stokes solver: validation/navier-stokes.md
  - Performance:
      - performance/index.md
      - Benchmarks: performance/results.md
      - Threads: performance/threads.md
      - Against OpenFOAM: performance/fair.md
      - Environment throughput: performance/environment.md
  - Reliability: reliability.md
  - Failure behaviour: failure-behaviour.md
  - Architecture: architecture.md
  - API reference:
      - reference/index.md
      - vivsim.api: reference/api.md
      - vivsim.env: reference/env.md
      - vivsim.control.base: reference/control.md
      - vivsim.fluid.base: reference/fluid.md
      - vivsim.body.base: reference/body.md
