site_name: baloco
site_description: Dynamically balanced CoM trajectories for legged robots with multiple non-coplanar contacts
docs_dir: docs
site_dir: build/site
use_directory_urls: false  # every page is a file: the built site opens offline from file://
strict: true

theme:
  name: material
  font: false  # no Google Fonts: the site needs no network
  features:
    - navigation.sections
    - content.code.copy

plugins:
  - search  # its index and worker are local files: served over http (mkdocs serve, or any static server)
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight

# docs/results.md is the committed reproduce run the claims test reads (tests/studies/test_claims.py), not a page:
# its figures stay in the run's own folder.
exclude_docs: |
  results.md

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The model and its scope: scope.md
  - Methods:
      - aqp (Section 3): aqp.md
      - fppsca (Section 4): fppsca.md
      - Diagnose and free timing: diagnose.md
  - Scenarios: scenarios.md
  - Formats: formats.md
  - Robots: robot.md
  - MPC: mpc.md
  - Studies: studies.md
  - Benchmarks: benchmarks.md
  - Viewer: viewer.md
  - Design: design.md
  - API reference:
      - api/index.md
      - baloco: api/baloco.md
      - baloco.model: api/model.md
      - baloco.trajectory: api/trajectory.md
      - baloco.balance: api/balance.md
      - baloco.conic: api/conic.md
      - baloco.methods: api/methods.md
      - baloco.control: api/control.md
      - baloco.robot: api/robot.md
      - baloco.view and baloco.plot: api/view.md
      - baloco.exceptions: api/exceptions.md
