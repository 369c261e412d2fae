# The documentation site: `pip install -e '.[docs]'` then `mkdocs build --strict` (CI does),
# or `mkdocs serve` while writing. Pages are docs/*.md; the API reference is generated
# from the docstrings of vbench's public contract.
site_name: vbench
site_description: A plugin-based benchmark suite for active binocular vision (vergence control)
docs_dir: docs
site_dir: site
exclude_docs: |
  _hooks/
hooks:
  - docs/_hooks/repo_files.py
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
validation:
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Scenarios: scenarios.md
  - Reproduction: reproduction.md
  - Model: model.md
  - Leaderboard and submissions: leaderboard.md
  - Writing a plugin: plugins.md
  - How the code is laid out: architecture.md
  - Backends: backends.md
  - Ray: ray.md
  - Gymnasium and RL: gym.md
  - The real robot: robot.md
  - API reference:
      - vbench.api: reference/api.md
      - vbench.scene: reference/scene.md
      - vbench.imaging, vbench.geometry: reference/helpers.md
      - vbench.hookspecs: reference/hookspecs.md
      - vbench.testing: reference/testing.md
      - Submission records: reference/submission.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [benchmark, plugins]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
