# Jupyter Book 1.x configuration. Builds offline and strictly: `jupyter-book build . -W --keep-going`.
title: "wingaero: composite wings carrying external stores"
author: The wingaero developers
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [".venv", "_build", "README.md", "benchmarks", "tests", "data", ".pytest_cache", ".hypothesis"]

execute:
  execute_notebooks: force      # every page Sphinx reads is executed; book/_ext/stale_pages.py has it read each page whose inputs changed
  timeout: 1200
  raise_on_error: true
  allow_errors: false

parse:
  myst_enable_extensions: [dollarmath, amsmath, colon_fence, deflist]

bibtex_bibfiles:
  - book/references.bib

html:
  use_repository_button: false
  use_issues_button: false
  home_page_in_navbar: true

latex:
  use_jupyterbook_latex: false   # the book is built as HTML only

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  thebe: false

sphinx:
  local_extensions:
    stale_pages: book/_ext        # re-reads (re-executes) a page when its source, wingaero/, data/ or the lock changed
    cores: book/_ext              # reads (executes) two pages at a time (read_jobs): jupyter-book 1 runs Sphinx on one
  extra_extensions:
    - sphinx-mathjax-offline
    - sphinx.ext.autodoc          # the API reference (book/20-api.md) from the package's docstrings
    - sphinx.ext.napoleon         # which are numpydoc
  config:
    napoleon_numpy_docstring: true
    napoleon_google_docstring: false
    autodoc_member_order: bysource
    autodoc_preserve_defaults: true   # signatures show `tolerance=DEFAULT_TOLERANCE`, not a repr or a path
    autodoc_typehints: none           # the types are in the docstrings; `float | None` in a signature reads as a table
    numfig: true
    numfig_format:                # the book's own figures, never to be read as the paper's "Fig. N"
      figure: "Figure %s"
      table: "Table %s"
      code-block: "Listing %s"
    math_numfig: true
    math_eqref_format: "Eq. ({number})"
    bibtex_reference_style: author_year
    nb_merge_streams: true
    nb_render_markdown_format: myst
    html_show_copyright: true
