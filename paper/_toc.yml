format: jb-book
root: intro
chapters:
  - file: method
  - file: results
  - file: comparison
  - file: attribution
  - file: elongated
  - file: continuum
  - file: lmgc90
  - file: runs
  - file: tradeoff
