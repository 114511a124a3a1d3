format: jb-book
root: intro
chapters:
  - file: method
  - file: results
  - file: comparison
  - file: runs
  - file: tradeoff
