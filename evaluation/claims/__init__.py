"""Claim measurements. Every module here registers claims with
:func:`evaluation.claims.registry.register_claim`; the registry imports them all."""
