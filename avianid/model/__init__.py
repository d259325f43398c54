"""Bird models: morphology (species TOML), URDF generation and the Pinocchio models built from them."""
