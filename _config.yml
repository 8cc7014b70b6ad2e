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
  # The book's icon on every page (without one, browsers ask the server root for /favicon.ico:
  # a 404 in every first visit's console); the live JupyterLab pages link it too (_ext/book_live.py).
  favicon: _ext/static/favicon.svg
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
    # references to the API reference by object: mechanics.integrate.simulate -> mechanics.simulate
    api_reference: _ext
  extra_extensions:
    - sphinx_proof
    - sphinx_exercise
    # MathJax 3 files shipped in the Python package, copied into _static/mathjax: no CDN
    - sphinx-mathjax-offline
    # The appendix "The mechanics library" (book/api/): entries generated from the docstrings.
    # autodoc imports mechanics and renders each object; napoleon (part of Sphinx, so no new
    # dependency) reads the numpydoc sections (Parameters, Returns, Raises, Examples);
    # autosummary makes the table at the top of each group page (no stub pages: see below).
    - sphinx.ext.autodoc
    - sphinx.ext.autosummary
    - sphinx.ext.napoleon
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
    # The API reference repeats the chapters' words in every docstring: no key-term entries there.
    book_index_skip: [book/errata, book/references, book/api/index, book/api/derive, book/api/simulate,
                      book/api/analyse, book/api/systems, book/api/rigid_bodies, book/api/draw]
    # Explorers carry a PNG of their default figure; the static book shows that PNG
    # (a slider cannot run without a kernel) and loads no widget JavaScript from a CDN.
    nb_mime_priority_overrides:
      - ["html", "application/vnd.jupyter.widget-view+json", null]
    nb_ipywidgets_js: {}
    # ---- the API reference (book/api/*.md) -------------------------------------------------
    # Entries are written on the group pages (```{autofunction}``` etc.), and the autosummary
    # tables only list them: autosummary_generate is off, so no stub pages are generated (Jupyter
    # Book builds only the files in _toc.yml; generated stubs would be orphans or need a toc of
    # their own) and nothing generated is committed.
    autosummary_generate: false
    autodoc_member_order: bysource
    autodoc_default_options:
      members: false
    # The docstrings give every type in words (numpydoc); the annotations in signatures would
    # be cross-references to numpy/sympy/matplotlib, which cannot resolve offline (no intersphinx).
    autodoc_typehints: none
    autodoc_class_signature: mixed
    autoclass_content: class
    napoleon_google_docstring: false
    napoleon_numpy_docstring: true
    napoleon_use_rtype: false
    napoleon_use_param: true
    napoleon_include_init_with_doc: false
    # Type words become links where they name an object of this book ("Trajectory"); the rest
    # are listed in nitpick_ignore_regex below.
    napoleon_preprocess_types: true
    napoleon_type_aliases:
      Trajectory: mechanics.Trajectory
      LagrangianSystem: mechanics.LagrangianSystem
      NumericLagrangianSystem: mechanics.NumericLagrangianSystem
      HamiltonianSystem: mechanics.HamiltonianSystem
      NumericHamiltonianSystem: mechanics.NumericHamiltonianSystem
      NormalModes: mechanics.NormalModes
      FreeRigidBody: mechanics.FreeRigidBody
      HeavySymmetricTop: mechanics.HeavySymmetricTop
      Explorer: mechanics.widgets.Explorer
      IntegrationError: mechanics.IntegrationError
    # Nitpicky (-n) checks every cross-reference. Type words of the docstrings that name no
    # object of this book (Python, numpy, scipy, sympy, matplotlib and ipywidgets types, and
    # numpydoc's words like "array_like" or "shape (N,)") cannot be linked offline: listed here.
    nitpick_ignore_regex:
      # other libraries' objects (no intersphinx offline: the book loads and links nothing outside)
      - ["py:.*", "(numpy|np|scipy|sympy|sp|matplotlib|mpl|ipywidgets|IPython|numba|math|typing|collections)(\\..*)?"]
      # Python's constants in prose (``True``) and private helpers named in a docstring
      - ["py:obj", "True|False|None|Ellipsis|NotImplemented"]
      - ["py:.*", "(.*\\.)?_[A-Za-z]\\w*"]
      # numpydoc type words: every lower-case type ("float", "array_like", "sequences", "callable",
      # "sympy expression") and the other libraries' class names used bare in the docstrings
      - ["py:class", "[a-z_][a-z0-9_ ]*"]
      - ["py:class", "(ndarray|Matrix|Symbol|Function|Expr|Eq|Basic|Figure|Axes|Axes3D|Artist|Line2D|Widget|VBox|HBox|Output|Image|HTML|FuncAnimation|Callable|Sequence|Iterable|Mapping|Path|PathLike|ODEResult|OdeResult|CPUDispatcher|Dispatcher)"]
      # napoleon's pieces of "ndarray, shape (N, 3)", "{'body', 'space'}", "float, default 1.0"
      - ["py:class", ".*[ ,()=<>\\[\\]{}'\"].*|\\.\\.\\.|[A-Za-z]|[0-9.e+-]+"]
