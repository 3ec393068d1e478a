"""The frequency domain: motion RAOs, spectral responses, mean drift, station maps."""
