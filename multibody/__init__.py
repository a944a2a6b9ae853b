"""Exudyn multibody reference models: bushing chain, 7-pitch test span, closed track circuit."""
