//! HSOME: the Hierarchical Self-Organizing Map-based Encoding of Pierris & Dahl.
