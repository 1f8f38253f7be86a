# The documentation site: the pages of docs/ (each also readable on its own as Markdown) and an API
# reference built from the docstrings. `mkdocs serve` to read it locally, `mkdocs build --strict`
# to check it (tests/test_docsite.py does).
site_name: fieldscout
site_description: Reactive reconnaissance of unknown scalar fields with one point sensor
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Using fieldscout:
      - Command line: cli.md
      - Scenario files: scenarios.md
      - Parameter sweeps: sweeps.md
      - Mission language: language.md
      - Fields: fields.md
      - Bringing your own data: data.md
      - Maps and strategies: mapping.md
      - Theory: theory.md
      - The paper's figures: figures.md
      - On a real robot: robot.md
      - Learning environments: envs.md
  - Design and development:
      - Design: design.md
      - Developers: dev.md
  - API reference:
      - fieldscout: api/fieldscout.md
      - fieldscout.mdl: api/mdl.md
      - fieldscout.fields: api/fields.md
      - fieldscout.strategies: api/strategies.md
      - fieldscout.mapping: api/mapping.md
      - fieldscout.theory: api/theory.md
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_submodules: false
            members_order: source
            filters: ["!^_"]
            heading_level: 2
            merge_init_into_class: true
            separate_signature: true
