# Jupyter Book 1.x configuration of the reproduction report. Build with `python paper/build.py`
# (generates paper/_generated/ from data/, draws figures/out/, then runs `jupyter-book build paper/`).
title: "Slip velocity in dense granular flows: a reproduction"
author: granular_slip
only_build_toc_files: true
exclude_patterns: [_build, _generated, _ext, "*.py"]

execute:
  execute_notebooks: "off"

parse:
  myst_enable_extensions: [colon_fence, dollarmath, substitution]

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: true

launch_buttons:
  thebe: false

sphinx:
  extra_extensions:
    - sphinx-mathjax-offline     # MathJax served from _static: the book reads offline
  local_extensions:
    book_variables: _ext         # loads _generated/variables.json as MyST substitutions
  config:
    mathjax_path: mathjax/tex-chtml.js
    html_show_copyright: false
    smartquotes: false           # the HTML shows the generated strings verbatim
    numfig: false                # figures are named after the letter's (Fig. 1-4), whichever are drawn
    suppress_warnings: [myst.domains]
