# Documentation of mpsframe: `pip install -e ".[docs]" && mkdocs build --strict` (output in site/).
# Parts of the pages are generated from the code by docs/hooks/mpsframe_docs.py
# (config reference, component pages, docstrings); the validation page by docs/make_validation.py.
site_name: mpsframe
site_description: Moving Particle Semi-implicit (MPS) framework for free-surface flows
docs_dir: docs
site_dir: site
theme:
  name: readthedocs
  navigation_depth: 3
hooks:
  - docs/hooks/mpsframe_docs.py
exclude_docs: |
  hooks/
  *.py
  validation/*.nc
  validation/*.json
markdown_extensions:
  - toc:
      permalink: true
  - admonition
  - tables
  - fenced_code
validation:
  links:
    not_found: warn
    anchors: warn
    unrecognized_links: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Results, ParaView and restarts: results.md
  - Particles from a file: particles_file.md
  - Python API: python.md
  - Config reference: config.md
  - Components:
      - Kernels: components/kernel.md
      - Pressure solvers: components/pressure.md
      - Viscosity models: components/viscosity.md
      - Turbulence models: components/turbulence.md
      - Pressure-gradient forms: components/gradient.md
      - Stabilisers: components/stabiliser.md
      - Boundary handlers: components/boundary.md
      - Scenes: components/scene.md
      - Probes: components/probe.md
      - Metrics: components/metric.md
  - Geometry (shapes, STL): geometry.md
  - Sensors: sensors.md
  - Writing a plugin: plugins.md
  - Architecture: architecture.md
  - Accuracy and stabilisation: accuracy.md
  - Validation: validation.md
  - Impact pressure: impact_pressure.md
  - Projection MPS (PPE): ppe.md
  - Non-Newtonian fluids: rheology.md
  - Open boundaries: open_boundaries.md
  - Turbulent open channels: turbulence.md
  - Studies and mpsframe validate: studies.md
  - Benchmarks: benchmarks.md
