"""Node-tree builders: declarative specs (one module per family of groups) and the builder that makes them."""
