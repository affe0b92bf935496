# Jupyter Book 1.0.x configuration. Build from the repository root:
#   jupyter-book build . --config book/_config.yml --toc book/_toc.yml --path-output book
# (make book does this), so that notebooks/ sits beside book/.
title: "CBERS-SRP: the solar-radiation-pressure torque on CBERS-4A"
author: "The cbers-srp authors"
copyright: "2026"
only_build_toc_files: true
exclude_patterns:
  - .venv/*
  - .venv-*/*
  - "**/.ipynb_checkpoints"
  - "**/_build"
  - README.md
  - CONTRIBUTING.md
  - benchmarks/*
  - tests/*
  - src/*
  - .pytest_cache/*
  - .hypothesis/*
  - .ci/*
  - out/*
  - "**/README.md"

execute:
  execute_notebooks: force
  allow_errors: false
  timeout: 900
  stderr_output: show

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - substitution

bibtex_bibfiles:
  - book/references.bib

html:
  use_issues_button: false
  use_repository_button: false
  use_edit_page_button: false
  # Each page offers its source for download (a chapter's .ipynb, from _sources/; no network).
  use_download_button: true
  use_fullscreen_button: false
  home_page_in_navbar: true

launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: ""
  jupyterhub_url: ""
  thebe: false
  colab_url: ""

sphinx:
  local_extensions:
    offline_assets: _ext
    plotly_assets: _ext
    print_edition: _ext
    bibstyle: _ext
    book_pages: _ext
    preexecute: _ext
  config:
    bibtex_reference_style: author_year
    bibtex_default_style: cbers
    html_show_copyright: false
    nb_ipywidgets_js: {}
    nb_execution_raise_on_error: true
    nb_execution_show_tb: true
    nb_render_markdown_format: myst
    # A cell's prints are one block on the page, however the kernel's stream happened to be
    # cut into messages (timing under load split one print's text into two output blocks,
    # so the same notebook rendered two ways: tests/test_book_preexecute.py).
    nb_merge_streams: true
    math_numfig: true
    numfig: true
    # The interactive figures (cbers_srp.interactive) carry plotly's own mime type for
    # JupyterLab beside text/html; the HTML book uses the text/html and skips the other.
    suppress_warnings: ["mystnb.unknown_mime_type"]
    html_theme_options:
      use_download_button: true
      search_bar_text: "Search the book"
