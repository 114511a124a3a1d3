format: jb-book
root: intro
chapters:
  - file: method
  - file: results
  - file: comparison
  - file: attribution
  - file: continuum
  - file: lmgc90
  - file: runs
  - file: tradeoff
