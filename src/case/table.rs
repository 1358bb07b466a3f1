//! `table!`: a case-file table declared once, each key with its doc, type and default;
//! `keyword!`: the keywords a key takes.

/// Declares a table of a case file: a struct whose keys are all optional (a missing key
/// takes its default) and unknown keys refused (`deny_unknown_fields`), with its `Default`
/// impl made from the value written beside each field (`pub t_end: f64 = 12e-3,`). A key's
/// doc, type and default so stand in one place instead of two lists kept in step by hand.
///
/// Field attributes (`#[serde(rename = "R")]`, `skip_serializing_if`) pass through; the
/// tables generic over their model ([`super::keys`]) are written out by hand.
macro_rules! table {
    (
        $(#[$attr:meta])*
        pub struct $name:ident {
            $(
                $(#[$field_attr:meta])*
                pub $field:ident: $ty:ty = $default:expr
            ),* $(,)?
        }
    ) => {
        $(#[$attr])*
        #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct $name {
            $(
                $(#[$field_attr])*
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                $name {
                    $($field: $default,)*
                }
            }
        }
    };
}
pub(super) use table;

/// Declares the keywords a case-file key takes: a unit enum whose variants are spelled in
/// kebab case (`FirstOrder` is `"first-order"`), copyable and comparable. Variant attributes
/// (`#[serde(rename = "R")]`) pass through.
macro_rules! keyword {
    (
        $(#[$attr:meta])*
        pub enum $name:ident {
            $(
                $(#[$variant_attr:meta])*
                $variant:ident
            ),* $(,)?
        }
    ) => {
        $(#[$attr])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
        #[serde(rename_all = "kebab-case")]
        pub enum $name {
            $(
                $(#[$variant_attr])*
                $variant,
            )*
        }
    };
}
pub(super) use keyword;
