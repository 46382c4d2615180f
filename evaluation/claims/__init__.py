"""Claim measurements. Every module here registers claims with
:func:`evaluation.claims.claim_registry.register_claim`; the registry imports them all."""
