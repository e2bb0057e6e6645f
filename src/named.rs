//! Options spelled by name. Every string option of the API (a solver, a window, a tracking method, ...) is an enum
//! that implements [`Named`]: one table of names per enum, read by the one parser [`parse`] (one error message for
//! all) and listed for the Python layer by [`crate::options`], so a name is declared once.

use crate::error::{Error, Result};

/// An enum chosen by name.
pub trait Named: Copy + PartialEq + 'static {
    /// Every variant once, with its name, in the order the documentation lists them.
    const NAMES: &'static [(&'static str, Self)];
    /// Other spellings accepted on input (scipy's aliases of a window, say); never listed nor printed. Names and
    /// aliases match exactly (case included), as everywhere in the API.
    const ALIASES: &'static [(&'static str, Self)] = &[];

    /// The name of this variant, as [`Named::NAMES`] spells it.
    fn name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(_, v)| *v == self)
            .map(|(n, _)| *n)
            .expect("every variant has a name")
    }

    /// Every name, in [`Named::NAMES`] order.
    fn names() -> Vec<&'static str> {
        Self::NAMES.iter().map(|(n, _)| *n).collect()
    }

    /// The variant called `value` (a name or an alias), if any.
    fn lookup(value: &str) -> Option<Self> {
        Self::NAMES
            .iter()
            .chain(Self::ALIASES)
            .find(|(n, _)| *n == value)
            .map(|(_, v)| *v)
    }
}

/// The variant of `T` called `value`; `name` is the argument as the user spells it, for the error
/// "<name>: unknown value 'x'; expected one of 'a', 'b'".
pub fn parse<T: Named>(name: &str, value: &str) -> Result<T> {
    T::lookup(value).ok_or_else(|| unknown::<T>(name, value))
}

/// The error of [`parse`].
pub(crate) fn unknown<T: Named>(name: &str, value: &str) -> Error {
    let expected: Vec<String> = T::names().iter().map(|n| format!("'{n}'")).collect();
    Error::arg(
        name,
        format!("unknown value '{value}'; expected one of {}", expected.join(", ")),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Colour {
        Red,
        Green,
    }

    impl Named for Colour {
        const NAMES: &'static [(&'static str, Self)] = &[("red", Colour::Red), ("green", Colour::Green)];
        const ALIASES: &'static [(&'static str, Self)] = &[("vert", Colour::Green)];
    }

    #[test]
    fn names_round_trip_and_aliases_parse_but_are_not_listed() {
        for &(n, v) in Colour::NAMES {
            assert_eq!(parse::<Colour>("colour", n).unwrap(), v);
            assert_eq!(v.name(), n);
        }
        assert_eq!(parse::<Colour>("colour", "vert").unwrap(), Colour::Green);
        assert_eq!(Colour::names(), ["red", "green"]);
        // Case matters.
        assert!(parse::<Colour>("colour", "Red").is_err());
    }

    #[test]
    fn an_unknown_value_names_the_argument_and_lists_the_names() {
        let e = parse::<Colour>("paint", "blue").unwrap_err();
        assert_eq!(
            e.to_string(),
            "paint: unknown value 'blue'; expected one of 'red', 'green'"
        );
    }
}
