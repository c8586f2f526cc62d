# The documentation site (issue 29): python3 -m pip install -e ".[docs]" && mkdocs build --strict
site_name: uavintercept
site_description: >-
  UAV swarm active interception in 2D: fan sensing, Voronoi defence, velocity-obstacle
  evasion, batched Monte Carlo.
copyright: uavintercept, MIT licence
# pages as files (reference/running.html, not reference/running/): the site works opened from
# disk (site/index.html), where a link to a folder shows the folder, as well as served
use_directory_urls: false

theme:
  name: material
  font: false  # the system's fonts: the site loads nothing from outside it
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      toggle:
        icon: material/weather-night
        name: Dark mode
    - scheme: slate
      toggle:
        icon: material/weather-sunny
        name: Light mode

extra_css:
  - stylesheets/extra.css

# every link is checked: a broken one, a missing page or anchor fails `mkdocs build --strict`
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

# the hook's helpers (docs/_hooks) are not pages of the site
exclude_docs: |
  /_hooks/

hooks:
  - docs/_hooks/uavintercept_docs.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - mkdocs-jupyter:
      execute: false  # rendered with the outputs stored in the notebook
      include: ["*.ipynb"]
      ignore_h1_titles: true  # the nav's title, "Tutorial"
      cache: false  # (one notebook: converted in a second, no .cache/ folder)
      include_source: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              - docs/_hooks/griffe_docstrings.py  # "a, b: text" entries; Sphinx roles
            docstring_style: google
            docstring_options:
              warn_missing_types: false  # the types are in the signatures
              returns_multiple_items: false  # a Returns section is prose: one item
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            members_order: source
            show_if_no_docstring: false
            heading_level: 2

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorial: tutorial.ipynb
  - User guide:
      - The model: model.md
      - Outputs: outputs.md
      - Strategies: strategies.md
      - Writing a strategy: writing-a-strategy.md
      - Sweeps: sweeps.md
      - Calibration: calibration.md
      - Environments: environments.md
      - Replay: replay.md
      - Optimal play: optimal-play.md
      - Swarm against swarm: swarms.md
      - Imperfect sensing and links: sensing.md
      - The standard benchmark: leaderboard.md
      - Performance: performance.md
      - Reproduction: reproduction.md
      - Architecture: architecture.md
  - Specification: SPEC.md
  - API reference:
      - reference/index.md
      - Running a scenario: reference/running.md
      - Experiments and sweeps: reference/experiments.md
      - Strategies: reference/strategies.md
      - Views and state: reference/views.md
      - Geometry: reference/geometry.md
      - uavintercept.envs: reference/envs.md
      - uavintercept.testing: reference/testing.md
      - Command line: reference/cli.md
