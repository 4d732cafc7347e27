// placeholder until the World lands
