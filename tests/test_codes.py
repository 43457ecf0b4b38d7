"""Every kernel outcome has one code, and one meaning (lepp/_codes.py)."""
import lepp._codes as codes


def test_outcome_codes_are_distinct():
    outcome = {k: v for k, v in vars(codes).items()
               if k.isupper() and not k.startswith("LAWSON_") and k not in ("NONE", "HULL", "SUPER")}
    seen = {}
    for name, value in outcome.items():
        assert value not in seen, f"{name} and {seen[value]} share the code {value}"
        seen[value] = name
