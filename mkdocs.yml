# The documentation site: `make docs` (mkdocs build --strict into site/). The validation
# settings make every link to a missing page or anchor a warning, which --strict fails on.
site_name: xrl-explain
site_description: Explanations of reinforcement-learning agents as probabilities of success
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences

validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

nav:
  - Home: index.md
  - The service: service.md
  - Pages for people: pages.md
  - User studies: studies.md
  - Bring your own agent: own-agents.md
  - Three ways to a probability of success: estimators.md
  - Reproducing the paper:
      - Navigation: navigation.md
      - Object sorting: sorting.md
  - Deployment: deployment.md
  - Benchmarks: benchmarks.md
  - Layout and development: development.md
