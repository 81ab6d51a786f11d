//! Where a byte of a parsed TOML document lies, as a path of keys and array indices, and the
//! same place in another parse of the file. The text that is deserialised has the `--set`
//! overrides applied, which insert lines and change values' lengths; an error found in it
//! is reported at the same key or value of the file as written.

use std::ops::Range;
use toml_edit::{Item, Table, TableLike, Value};

/// One step of a path into a document.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum Step {
    Key(String),
    Index(usize),
}

/// Which span of an entry a byte falls in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Part {
    Key,
    Value,
}

/// The innermost key or value that holds a byte.
#[derive(Debug)]
pub(super) struct Place {
    pub path: Vec<Step>,
    pub part: Part,
    pub span: Range<usize>,
}

impl Place {
    /// The path's keys up to its first array index: the part a `--set` key path can name.
    pub fn leading_keys(&self) -> Vec<&str> {
        self.path
            .iter()
            .map_while(|step| match step {
                Step::Key(k) => Some(k.as_str()),
                Step::Index(_) => None,
            })
            .collect()
    }
}

/// The innermost entry of `root` whose key or value span holds byte `at`.
pub(super) fn locate(root: &Table, at: usize) -> Option<Place> {
    let mut path = Vec::new();
    let (part, span) = in_table(root, at, &mut path)?;
    Some(Place { path, part, span })
}

/// The span of `part` of the entry at `path` in `root`.
pub(super) fn find(root: &Table, path: &[Step], part: Part) -> Option<Range<usize>> {
    let (last, parents) = path.split_last()?;
    let mut node = Node::Table(root);
    for step in parents {
        node = node.child(step)?.1;
    }
    let (key, node) = node.child(last)?;
    match part {
        Part::Key => key?.span(),
        Part::Value => node.span(),
    }
}

/// A table, an item or a value met on a path.
#[derive(Clone, Copy)]
enum Node<'a> {
    Table(&'a dyn TableLike),
    /// An array of tables' element, reached by index; its span is its `[[name]]` header.
    Element(&'a Table),
    Item(&'a Item),
    Value(&'a Value),
}

impl<'a> Node<'a> {
    /// The child at `step`, with its key where it has one.
    fn child(self, step: &Step) -> Option<(Option<&'a toml_edit::Key>, Node<'a>)> {
        match (self, step) {
            (Node::Table(t), Step::Key(k)) => t
                .get_key_value(k)
                .map(|(key, item)| (Some(key), Node::Item(item))),
            (Node::Element(t), Step::Key(_)) => Node::Table(t).child(step),
            (Node::Item(Item::Table(t)), Step::Key(_)) => Node::Table(t).child(step),
            (Node::Item(Item::Value(v)), _) => Node::Value(v).child(step),
            (Node::Item(Item::ArrayOfTables(a)), Step::Index(i)) => {
                a.get(*i).map(|t| (None, Node::Element(t)))
            }
            (Node::Value(Value::InlineTable(t)), Step::Key(_)) => Node::Table(t).child(step),
            (Node::Value(Value::Array(a)), Step::Index(i)) => {
                a.get(*i).map(|v| (None, Node::Value(v)))
            }
            _ => None,
        }
    }

    fn span(self) -> Option<Range<usize>> {
        match self {
            Node::Table(_) => None,
            Node::Element(t) => t.span(),
            Node::Item(i) => i.span(),
            Node::Value(v) => v.span(),
        }
    }
}

fn holds(span: Option<Range<usize>>, at: usize) -> Option<Range<usize>> {
    span.filter(|s| s.start <= at && at < s.end.max(s.start + 1))
}

fn in_table(
    table: &dyn TableLike,
    at: usize,
    path: &mut Vec<Step>,
) -> Option<(Part, Range<usize>)> {
    for (name, item) in table.iter() {
        path.push(Step::Key(name.to_owned()));
        let key = table.key(name).and_then(toml_edit::Key::span);
        if let Some(found) = in_item(key, item, at, path) {
            return Some(found);
        }
        path.pop();
    }
    None
}

/// The innermost place in `item` (whose key spans `key`): its children first.
fn in_item(
    key: Option<Range<usize>>,
    item: &Item,
    at: usize,
    path: &mut Vec<Step>,
) -> Option<(Part, Range<usize>)> {
    let inner = match item {
        Item::Table(t) => in_table(t, at, path),
        Item::ArrayOfTables(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, t)| in_element(path, i, t.span(), at, |path| in_table(t, at, path))),
        Item::Value(v) => in_value(v, at, path),
        Item::None => None,
    };
    inner
        .or_else(|| holds(key, at).map(|s| (Part::Key, s)))
        .or_else(|| holds(item.span(), at).map(|s| (Part::Value, s)))
}

/// The innermost place inside `value` (an inline table's entries, an array's elements).
fn in_value(value: &Value, at: usize, path: &mut Vec<Step>) -> Option<(Part, Range<usize>)> {
    match value {
        Value::InlineTable(t) => in_table(t, at, path),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, v)| in_element(path, i, v.span(), at, |path| in_value(v, at, path))),
        _ => None,
    }
}

/// The innermost place in element `i` of an array (whose own span is `own`): `inner`'s,
/// else the element itself.
fn in_element(
    path: &mut Vec<Step>,
    i: usize,
    own: Option<Range<usize>>,
    at: usize,
    inner: impl FnOnce(&mut Vec<Step>) -> Option<(Part, Range<usize>)>,
) -> Option<(Part, Range<usize>)> {
    path.push(Step::Index(i));
    let found = inner(path).or_else(|| holds(own, at).map(|s| (Part::Value, s)));
    if found.is_none() {
        path.pop();
    }
    found
}
