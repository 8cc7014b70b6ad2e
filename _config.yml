# Jupyter Book 1.x configuration; the book root is the repository root.
title: Lagrangian Mechanics and Rigid Body Motion
author: The Lagrangian Mechanics and Rigid Body Motion authors
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns:
  - _build
  - .venv
  - "**/.ipynb_checkpoints"
  - "book/errata/*"
  - test-artifacts
  - _ext
  # fragments included by chapters ({include}), not pages of their own
  - "book/includes/*"
  - .live-cache

execute:
  # Notebooks are committed without bulky outputs; the build executes them once and caches.
  execute_notebooks: cache
  timeout: 300
  allow_errors: false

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
  use_multitoc_numbering: true
  home_page_in_navbar: true
  # Repository/edit/issue buttons need repository.url (see below); _ext/book_html.py turns the
  # repository button on when a URL is given, and off otherwise.
  use_repository_button: false
  use_edit_page_button: false
  use_issues_button: false

# Where the book's source lives. Left empty on purpose: the book has no fixed public home yet.
# Whoever hosts the book sets `url` here (a GitHub repository, e.g. https://github.com/ORG/REPO)
# or sets BOOK_REPOSITORY_URL (and BOOK_REPOSITORY_BRANCH) when building; the theme then shows a
# link to the source (_ext/book_html.py). The download buttons (.ipynb, .md, .pdf) always show.
# The book runs live in the reader's browser without a server (_ext/book_live.py: JupyterLite
# with the Pyodide kernel, served from the site); it configures no hosted launch service.
repository:
  url: ""
  path_to_book: ""
  branch: main

sphinx:
  local_extensions:
    # alt text on every figure, no broken source/launch links, offline check of the HTML
    book_html: _ext
    # the live book: JupyterLite + Pyodide served from the site (BOOK_LIVE=0 skips it)
    book_live: _ext
  extra_extensions:
    - sphinx_proof
    - sphinx_exercise
    # MathJax 3 files shipped in the Python package, copied into _static/mathjax: no CDN
    - sphinx-mathjax-offline
  config:
    bibtex_reference_style: author_year
    numfig: true
    math_numfig: true
    numfig_secnum_depth: 1
    # Light theme unless the reader picks another (without it the theme logs a console error on
    # a reader's first visit: "invalid theme mode").
    html_context:
      default_mode: light
    # Self-hosted MathJax (sphinx-mathjax-offline copies it into _static/mathjax).
    mathjax_path: mathjax/tex-chtml.js
    # A link to the index of key terms ({index} entries in the chapters) under the navigation.
    templates_path: ["_ext/templates"]
    html_sidebars:
      "**": ["navbar-logo.html", "icon-links.html", "search-button-field.html", "sbt-sidebar-nav.html",
             "genindex-link.html"]
    # The index of key terms: each term is indexed where a chapter first uses it in its prose
    # (_ext/book_html.py); chapters add finer entries with MyST {index}`term`.
    book_index_terms:
      - action
      - Lagrangian
      - principle of stationary action
      - principle of least action
      - Euler-Lagrange equation
      - Lagrange's equations
      - generalised coordinates
      - constraint
      - cyclic coordinate
      - generalised momentum
      - conjugate momentum
      - conserved quantity
      - Noether's theorem
      - energy function
      - conjugate point
      - rigid body
      - body frame
      - space frame
      - rotation matrix
      - angular velocity
      - inertia tensor
      - principal axes
      - moment of inertia
      - parallel axis theorem
      - angular momentum
      - Euler's equations
      - intermediate axis
      - tennis racket theorem
      - Dzhanibekov effect
      - polhode
      - Euler angles
      - gimbal lock
      - quaternion
      - spherical pendulum
      - double pendulum
      - chaos
      - Lyapunov exponent
      - Poincaré section
      - symmetric top
      - heavy symmetric top
      - precession
      - nutation
      - sleeping top
      - effective potential
      - elliptic integral
      - symplectic integrator
      - energy drift
    book_index_skip: [book/errata, book/references]
    # Explorers carry a PNG of their default figure; the static book shows that PNG
    # (a slider cannot run without a kernel) and loads no widget JavaScript from a CDN.
    nb_mime_priority_overrides:
      - ["html", "application/vnd.jupyter.widget-view+json", null]
    nb_ipywidgets_js: {}
