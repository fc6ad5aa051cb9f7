//! An FMU's copy for a system (SSP): the system's parameter values as its start values,
//! both in `modelDescription.xml` and in `resources/startValues.txt`, which the binary
//! applies at fmi2Instantiate. Masters that ignore the SSD's parameter bindings (fmpy's
//! `simulate_ssp`, fmucontainer's containers) then run the system as designed. Inputs the
//! system leaves unconnected are left out of the copy's interface, so that no tool
//! reports them unconnected; their value references are unchanged.

use dynfts_logger::system::ssd::ParameterValue;

/// The text of a start value: Reals in their shortest round-trip form.
pub fn value_text(v: &ParameterValue) -> Option<String> {
    match v {
        ParameterValue::Real(x) => Some(format!("{x:?}")),
        ParameterValue::Integer(i) => Some(i.to_string()),
        ParameterValue::Boolean(b) => Some(b.to_string()),
        ParameterValue::String(_) => None,
    }
}

/// `resources/startValues.txt` for these `(name, value)` pairs.
pub fn start_file(component: &str, starts: &[(String, String)]) -> String {
    let mut out = format!(
        "# The parameter values of the system's component {component}, applied at \
         fmi2Instantiate.\n"
    );
    for (name, value) in starts {
        out.push_str(&format!("{name} = {value}\n"));
    }
    out
}

/// The value of attribute `name` in the tag text `tag`.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    let j = tag[i..].find('"')? + i;
    Some(&tag[i..j])
}

/// One ScalarVariable block with its start attribute set to `value` (added to its type
/// element when it has none).
fn with_start(block: &str, value: &str) -> Result<String, String> {
    let ty = ["<Real", "<Integer", "<Boolean", "<Enumeration", "<String"]
        .iter()
        .find_map(|t| {
            block
                .find(&format!("{t} "))
                .or_else(|| block.find(&format!("{t}/")))
        })
        .ok_or_else(|| "a ScalarVariable has no type element".to_string())?;
    let end = block[ty..].find('>').ok_or("an unclosed type element")? + ty;
    let element = &block[ty..end];
    let new_element = match attribute(element, "start") {
        Some(old) => element.replacen(
            &format!(" start=\"{old}\""),
            &format!(" start=\"{value}\""),
            1,
        ),
        None => {
            let name_end = element.find([' ', '/']).unwrap_or(element.len());
            format!(
                "{} start=\"{value}\"{}",
                &element[..name_end],
                &element[name_end..]
            )
        }
    };
    Ok(format!("{}{new_element}{}", &block[..ty], &block[end..]))
}

/// `xml` (a modelDescription.xml) with the start values `starts` and without the
/// variables named in `drop`; the ModelStructure's indices follow the new order.
pub fn model_description(
    xml: &str,
    starts: &[(String, String)],
    drop: &[String],
) -> Result<String, String> {
    let open =
        xml.find("<ModelVariables>").ok_or("no <ModelVariables>")? + "<ModelVariables>".len();
    let close = xml
        .find("</ModelVariables>")
        .ok_or("no </ModelVariables>")?;
    let mut out = String::from(&xml[..open]);
    // Old 1-based index -> new one (None: dropped).
    let mut index: Vec<Option<usize>> = Vec::new();
    let mut rest = &xml[open..close];
    let mut kept = 0;
    let mut seen = Vec::new();
    while let Some(i) = rest.find("<ScalarVariable") {
        let after = &rest[i..];
        let head_end = after.find('>').ok_or("an unclosed ScalarVariable")?;
        let len = if after[..head_end].ends_with('/') {
            head_end + 1
        } else {
            after
                .find("</ScalarVariable>")
                .ok_or("an unclosed ScalarVariable")?
                + "</ScalarVariable>".len()
        };
        let block = &after[..len];
        let name = attribute(&block[..head_end], "name").ok_or("a ScalarVariable has no name")?;
        seen.push(name.to_string());
        if drop.iter().any(|d| d == name) {
            index.push(None);
            // The block and the whitespace before it go.
            out.push_str(rest[..i].trim_end_matches([' ', '\n']));
        } else {
            kept += 1;
            index.push(Some(kept));
            out.push_str(&rest[..i]);
            match starts.iter().find(|(n, _)| n == name) {
                Some((_, v)) => out.push_str(&with_start(block, v)?),
                None => out.push_str(block),
            }
        }
        rest = &after[len..];
    }
    out.push_str(rest);
    for name in starts.iter().map(|(n, _)| n).chain(drop) {
        if !seen.contains(name) {
            return Err(format!("the model has no variable '{name}'"));
        }
    }
    // The ModelStructure refers to variables by index.
    let mut tail = String::new();
    let mut text = &xml[close..];
    let remap = |n: &str| -> Result<Option<usize>, String> {
        let k: usize = n
            .parse()
            .map_err(|_| format!("index '{n}' is not a number"))?;
        index
            .get(k.wrapping_sub(1))
            .copied()
            .ok_or_else(|| format!("index {k} names no variable"))
    };
    while let Some(i) = text.find("<Unknown ") {
        tail.push_str(&text[..i]);
        let end = text[i..].find("/>").ok_or("an unclosed Unknown")? + i + 2;
        let mut tag = text[i..end].to_string();
        if let Some(k) = attribute(&tag, "index") {
            let new =
                remap(k)?.ok_or_else(|| format!("index {k} (a dropped input) is an unknown"))?;
            tag = tag.replacen(&format!(" index=\"{k}\""), &format!(" index=\"{new}\""), 1);
        }
        if let Some(deps) = attribute(&tag, "dependencies") {
            let mut mapped = Vec::new();
            for d in deps.split_whitespace() {
                if let Some(n) = remap(d)? {
                    mapped.push(n.to_string());
                }
            }
            let old = format!(" dependencies=\"{deps}\"");
            tag = tag.replacen(&old, &format!(" dependencies=\"{}\"", mapped.join(" ")), 1);
        }
        tail.push_str(&tag);
        text = &text[end..];
    }
    tail.push_str(text);
    Ok(out + &tail)
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<fmiModelDescription>
  <ModelVariables>
    <ScalarVariable name="a" valueReference="1" causality="parameter" variability="fixed">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="2" causality="input">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="n" valueReference="3" causality="parameter" variability="fixed">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="4" causality="output">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="2"/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn starts_are_set_inputs_dropped_and_indices_follow() {
        let starts = [
            ("a".to_string(), "2.5".to_string()),
            ("n".to_string(), "7".to_string()),
        ];
        let out = model_description(XML, &starts, &["u".to_string()]).unwrap();
        assert!(out.contains(r#"<Real start="2.5"/>"#), "{out}");
        assert!(out.contains(r#"<Integer start="7"/>"#), "{out}");
        assert!(!out.contains(r#"name="u""#), "{out}");
        assert!(
            out.contains(r#"<Unknown index="3" dependencies=""/>"#),
            "{out}"
        );
        let e = model_description(XML, &[("b".into(), "1".into())], &[]).unwrap_err();
        assert!(e.contains("no variable 'b'"), "{e}");
    }
}
