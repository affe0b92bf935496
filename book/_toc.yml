format: jb-book
root: book/intro
chapters:
  - file: notebooks/01-frames
  - file: notebooks/02-orbit
  - file: notebooks/03-srp-theory
  - file: notebooks/04-simulation
  - file: notebooks/05-environment
  - file: notebooks/06-momentum
  - file: book/errata
  - file: book/notation
  - file: book/glossary
  - file: book/design
  - file: book/bibliography
