# Documentation site: MkDocs 1.x + Material (MkDocs 2 does not run Material: pin mkdocs<2).
# Build:   bash scripts/build_docs.sh            (regenerates the reproduction, then builds)
#          .venv/bin/mkdocs build --strict        (uses what docs/reproduction/generated holds)
# Read it: open site/index.html (works from file://, search included, no network needed).
site_name: csmisspec-theory
site_description: >-
  Choice-set misspecification in reward inference (Freedman, Shah & Dragan, 2020):
  classification, exact Boltzmann inference, gridworld planning and the paper's reproduction.
site_url: ""
strict: true
use_directory_urls: false  # file:// reading needs explicit index.html links

theme:
  name: material
  font: false              # no Google Fonts: system fonts, nothing fetched at reading time
  features:
    - navigation.tabs
    - navigation.sections
    - navigation.top
    - navigation.footer
    - navigation.indexes
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: deep orange
      accent: indigo

extra:
  polyfills:
    # The offline plugin would add this shim from a CDN; ship it instead.
    - assets/vendor/iframe-worker/shim.js

extra_css:
  - assets/vendor/katex/katex.min.css
  - stylesheets/extra.css
extra_javascript:
  - assets/vendor/katex/katex.min.js
  - assets/vendor/katex/contrib/auto-render.min.js
  - javascripts/katex-init.js

hooks:
  - docs/hooks/reproduction.py

plugins:
  - search
  - offline
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: ["."]
          options:
            extensions:
              - docs/hooks/griffe_sphinx.py:SphinxToMarkdown
            docstring_style: google
            docstring_section_style: table
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            # Whole signatures, one parameter a line when long: formatted by ruff (the docs
            # extra installs it; without black or ruff a signature is one unbroken line).
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            line_length: 80
            members_order: source
            merge_init_into_class: true
            filters: ["!^_"]
            heading_level: 2

markdown_extensions:
  - abbr
  - admonition
  - attr_list
  - def_list
  - footnotes
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.details
  - pymdownx.highlight:
      anchor_linenums: true
  - pymdownx.inlinehilite
  - pymdownx.superfences
  - pymdownx.tabbed:
      alternate_style: true
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

exclude_docs: |
  hooks/
  examples/
  reproduction/generated/*.md
  reproduction/sensitivity/*.md
  tutorial/generated/*.md
  tutorial/generated/*.txt
  assets/vendor/README.md

not_in_nav: |
  tutorial/generated/
  reproduction/generated/

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Tutorial:
      - tutorial/index.md
      - Classify and infer: tutorial/classify.md
      - The gridworld: tutorial/gridworld.md
      - Classify and evaluate a comparison: tutorial/comparison.md
  - How-to guides:
      - how-to/index.md
      - Reproduce the paper: how-to/reproduce.md
      - Property-test your reward learner: how-to/property-test.md
      - Load your own lava map: how-to/lava-map.md
      - Run a large experiment: how-to/large-experiment.md
      - Model a noisy or biased human: how-to/noisy-humans.md
      - Make my learner robust: how-to/robust-learner.md
      - Run a sweep on a cluster: how-to/sweeps.md
      - Use your own gymnasium environment: how-to/gymnasium-env.md
  - Explanation:
      - explanation/index.md
      - RRiC inference: explanation/rric.md
      - The classification: explanation/classification.md
      - The symmetry theorem: explanation/symmetry.md
      - The worst case (B3): explanation/worst-case.md
      - Conventions: explanation/conventions.md
      - Feedback types:
          - explanation/feedback-types.md
          - Comparisons: explanation/feedback-comparison.md
          - Rankings: explanation/feedback-ranking.md
          - E-stops: explanation/feedback-estop.md
          - Corrections: explanation/feedback-correction.md
          - World state: explanation/feedback-world-state.md
      - Noisy and biased humans: explanation/humans.md
      - Choice-set-robust inference: explanation/robust-inference.md
      - The ecosystem's worlds: explanation/ecosystem-worlds.md
      - Architecture: explanation/architecture.md
  - Reference:
      - reference/index.md
      - Choice sets and the classifier: reference/choices.md
      - Inference: reference/inference.md
      - Measures: reference/measures.md
      - Symmetric distributions: reference/symmetry.md
      - Evaluation pipeline: reference/pipeline.md
      - Human and robot models: reference/models.md
      - Feedback types: reference/feedback.md
      - Errors: reference/errors.md
      - Validation: reference/validation.md
      - Gridworld: reference/gridworld.md
      - Tabular worlds and the ecosystem: reference/worlds.md
      - Sampling tuples: reference/sampling.md
      - Experiments and figures: reference/experiment.md
      - Reproduction: reference/reproduce.md
      - Sweeps: reference/sweeps.md
      - Hypothesis strategies: reference/strategies.md
  - Reproduction: reproduction/index.md
