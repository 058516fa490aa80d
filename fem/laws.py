"""The registry of interface formulations (``ContactSettings.law`` names one)."""

from __future__ import annotations

from fem.contact import ContactLawFactory
from fem.penalty import PenaltyCoulomb
from fem.settings import SettingsError

CONTACT_LAWS: dict[str, ContactLawFactory] = {
    "penalty": PenaltyCoulomb.from_settings,
    "augmented_lagrange": PenaltyCoulomb.augmented_from_settings,
}


def contact_law_factory(name: str) -> ContactLawFactory:
    """The factory registered under ``name``."""
    try:
        return CONTACT_LAWS[name]
    except KeyError:
        raise SettingsError(
            f"unknown contact law {name!r}; known: {sorted(CONTACT_LAWS)}"
        ) from None
