# csharp binding tests (see bindings/csharp/README.md)
