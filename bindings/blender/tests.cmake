# blender binding tests (see bindings/blender/README.md)
