// Placeholder until the writer owner lands it.
