site_name: episodic-air
site_description: AIR, episodic-memory-based anticipatory robot control (Endo & Arkin, ICRA 2008), on a simulated Pioneer 2-DX
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

# The committed artifacts (JSON, the hook's source) stay where the code and tests read them; only the pages
# and the pictures they show are built.
exclude_docs: |
  *.json
  !results/*.json
  hooks/
  errands/bags/

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

hooks:
  - docs/hooks/generated.py

extra_css:
  - stylesheets/extra.css

markdown_extensions:
  - tables
  - admonition
  - attr_list
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.details

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_submodules: false
            members_order: source
            filters: ["!^_"]
            heading_level: 2

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts:
      - Episode, event, belief, manoeuvre: concepts/index.md
      - The paper and our departures: concepts/departures.md
      - Manoeuvres: concepts/manoeuvres.md
  - Guides:
      - Your own map: guides/your-map.md
      - Errands and goals: guides/errands.md
      - Robot logs in and out: guides/robot-logs.md
      - The Gymnasium environment: guides/gymnasium.md
      - The library without the simulator: guides/library.md
      - Configuration: guides/configuration.md
  - Evaluation protocol: evaluation.md
  - Results:
      - Driving: results.md
      - Offline replay: results-replay.md
      - The paper's figures: results/REPORT.md
  - API reference:
      - Overview: api/index.md
      - episodic_air.config: api/config.md
      - episodic_air.memory: api/memory.md
      - episodic_air.episodic: api/episodic.md
      - episodic_air.behavior: api/behavior.md
      - episodic_air.world: api/world.md
      - episodic_air.envs: api/envs.md
      - episodic_air.logs: api/logs.md
      - episodic_air.peers: api/peers.md
      - episodic_air.evaluation: api/evaluation.md
      - The agent and its drives: api/agent.md
  - Development: development.md
  - Research log:
      - 2026-12-24, the manoeuvres and tuning rounds: research-log/2026-12-24.md
      - 2026-12-25, the frame fit, the follow, the wall search: research-log/2026-12-25.md
      - Measured and not adopted: experimental.md
