"""wingaero: aeroelasticity of composite plate-beam wings with external stores (Gern & Librescu 2000)."""
__version__ = "0.1.0"
