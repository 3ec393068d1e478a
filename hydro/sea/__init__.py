"""The sea: wave spectra and their synthesis into sea states."""
