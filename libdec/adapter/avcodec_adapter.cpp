// Placeholder until the adapter owner lands it.
