"""The front: the command line (`cli`), the viewer (`view`) and the small tools behind `twin fit`,
`twin circle` and `twin tour` (ARCHITECTURE.md)."""
