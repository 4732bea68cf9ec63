# The guide: .venv/bin/mkdocs serve (http://127.0.0.1:8000) or mkdocs build --strict (.ci/run)
site_name: usvuav
site_description: Cooperative USV-UAV guidance and control on ROS 2 Jazzy
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Your own path and mission: own-mission.md
  - Schemes, laws and links:
      - The shipped ones: schemes.md
      - Your own law, link or scheme: extending.md
  - Campaigns, Dask and Slurm: campaigns.md
  - Watching live: live.md
  - Off the lock-step: free-run.md
  - Bags, topics and tools: tools.md
  - The equations: equations.md
  - Results:
      - results/index.md
      - The mission, one seed: results/mission.md
      - results/table1_seeds.md
      - results/mismatch_schemes.md
      - results/mismatch.md
      - results/adaptation_ablation.md
      - results/rho_tradeoff.md
      - results/tau_u_rho.md
      - results/tau_r_front.md
      - results/delta_tradeoff.md
      - results/sea_states.md
      - results/uav_attitude_front.md
      - results/bad_link.md
      - results/drone_failsafe.md
      - results/envelope.md
      - results/bench.md
  - Performance: performance.md
  - Parameter reference: reference/parameters.md
  - Contributing: contributing.md
