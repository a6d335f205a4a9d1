//! A catalogue directory tree, loaded and indexed. (Owned by the catalogue work; stub.)
