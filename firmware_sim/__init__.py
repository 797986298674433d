"""firmware_sim: the data logger's firmware and the truth plant that produces measured logs."""
