"""The SER-Nav decision layer: relation sets, object evidence, propagation, scoring."""
