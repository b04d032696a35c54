//! OI tests: spec bytes, packet decodes, stream parser properties.
