"""Linear analyses in the frequency domain: state space, modes, Campbell, critical speeds, threshold, UCS, forced response."""
