//! Finds the line of a dotted key (`column.phi0`) in a TOML text, for error messages.

use toml::de::{DeTable, DeValue};

/// The 1-based line where the value of `dotted_key` starts, if the text has that key.
pub(super) fn line_of(text: &str, dotted_key: &str) -> Option<usize> {
    let root = DeTable::parse(text).ok()?;
    let mut table = root.get_ref();
    let mut parts = dotted_key.split('.').peekable();
    while let Some(part) = parts.next() {
        let (_, value) = table.iter().find(|(k, _)| k.get_ref().as_ref() == part)?;
        if parts.peek().is_none() {
            let offset = value.span().start;
            return Some(text[..offset.min(text.len())].matches('\n').count() + 1);
        }
        match value.get_ref() {
            DeValue::Table(t) => table = t,
            _ => return None,
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::line_of;

    #[test]
    fn finds_keys_in_tables_and_dotted_keys() {
        let text = "name = \"a\"\n[column]\nlength = 0.5\nphi0 = 0.9\n[front]\nwidth = 1e-3\n";
        assert_eq!(line_of(text, "name"), Some(1));
        assert_eq!(line_of(text, "column.phi0"), Some(4));
        assert_eq!(line_of(text, "front.width"), Some(6));
        assert_eq!(line_of(text, "column.missing"), None);
        assert_eq!(line_of("a.b = 1\n\nc.d = 2\n", "c.d"), Some(3));
    }
}
