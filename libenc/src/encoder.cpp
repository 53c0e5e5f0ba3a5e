// Placeholder until the encoder owner lands it.
