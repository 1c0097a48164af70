//! The XDMF 3 sidecar that lets ParaView (and VisIt) open the HDF5 output.
//!
//! Plain string building: the sidecar is small and its shape is fixed, so an XML library
//! would add a dependency and save nothing. The text refers to the `.h5` file by its bare
//! file name, so the pair can be moved or copied together.
//!
//! The sidecar is rewritten in full after every saved step (to a temporary file that is then
//! renamed over the old one, so a reader or a killed run never sees half a file), and it only
//! lists steps whose data the `.h5` file already holds and has flushed. Every `HDF` data item
//! declares the dataset's current extent, so it matches the file exactly after each rewrite.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// What the sidecar needs to know about the `.h5` file's layout.
#[derive(Debug, Clone)]
pub(crate) struct Sidecar {
    /// The `.h5` file name as it appears in the XML (already escaped).
    h5_name: String,
    ni: usize,
    nj: usize,
    /// Names of the time-dependent cell fields under `/flow`, in the order they are listed.
    flow_fields: Vec<&'static str>,
    /// Number of log elements, when the run has driftwood.
    n_elements: Option<usize>,
}

impl Sidecar {
    /// `h5_file_name` is the bare file name of the `.h5` file (no directory).
    pub(crate) fn new(
        h5_file_name: &str,
        ni: usize,
        nj: usize,
        flow_fields: &[&'static str],
        n_elements: Option<usize>,
    ) -> Self {
        Sidecar {
            h5_name: escape(h5_file_name),
            ni,
            nj,
            flow_fields: flow_fields.to_vec(),
            n_elements,
        }
    }

    /// The whole XDMF document for `flow_times.len()` saved flow steps and
    /// `log_times.len()` saved log steps. Step `k` of each collection reads time index `k`.
    pub(crate) fn render(&self, flow_times: &[f64], log_times: &[f64]) -> String {
        let (ni, nj) = (self.ni, self.nj);
        let nt = flow_times.len();
        let f = &self.h5_name;
        // ~1.5 kB per flow step plus the attributes; a rough reservation avoids regrowth.
        let mut s = String::with_capacity(1024 + nt * (900 + 450 * self.flow_fields.len()));
        s.push_str("<?xml version=\"1.0\" ?>\n");
        s.push_str("<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n");
        s.push_str("<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n");
        s.push_str("  <Domain>\n");

        open_collection(&mut s, "flow");
        for (k, &t) in flow_times.iter().enumerate() {
            open_step(&mut s, "flow", k, t);
            let _ = writeln!(
                s,
                "        <Topology TopologyType=\"2DSMesh\" Dimensions=\"{} {}\"/>",
                ni + 1,
                nj + 1
            );
            s.push_str("        <Geometry GeometryType=\"X_Y\">\n");
            for axis in ["x", "y"] {
                let _ = writeln!(
                    s,
                    "          <DataItem Dimensions=\"{} {}\" NumberType=\"Float\" Precision=\"8\" \
                     Format=\"HDF\">{f}:/grid/{axis}</DataItem>",
                    ni + 1,
                    nj + 1
                );
            }
            s.push_str("        </Geometry>\n");
            s.push_str(
                "        <Attribute Name=\"z_b\" AttributeType=\"Scalar\" Center=\"Cell\">\n",
            );
            let _ = writeln!(
                s,
                "          <DataItem Dimensions=\"{ni} {nj}\" NumberType=\"Float\" Precision=\"8\" \
                 Format=\"HDF\">{f}:/grid/z_b</DataItem>"
            );
            s.push_str("        </Attribute>\n");
            for name in &self.flow_fields {
                let _ = writeln!(
                    s,
                    "        <Attribute Name=\"{name}\" AttributeType=\"Scalar\" Center=\"Cell\">"
                );
                hyperslab(
                    &mut s,
                    "          ",
                    k,
                    nt,
                    &[ni, nj],
                    &format!("{f}:/flow/{name}"),
                );
                s.push_str("        </Attribute>\n");
            }
            s.push_str("      </Grid>\n");
        }
        s.push_str("    </Grid>\n");

        if let Some(ne) = self.n_elements {
            let nt = log_times.len();
            open_collection(&mut s, "logs");
            for (k, &t) in log_times.iter().enumerate() {
                open_step(&mut s, "logs", k, t);
                let _ = writeln!(
                    s,
                    "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{ne}\" \
                     NodesPerElement=\"1\"/>"
                );
                s.push_str("        <Geometry GeometryType=\"XY\">\n");
                hyperslab(
                    &mut s,
                    "          ",
                    k,
                    nt,
                    &[ne, 2],
                    &format!("{f}:/logs/elements"),
                );
                s.push_str("        </Geometry>\n");
                s.push_str("      </Grid>\n");
            }
            s.push_str("    </Grid>\n");
        }

        s.push_str("  </Domain>\n");
        s.push_str("</Xdmf>\n");
        s
    }
}

/// A `HyperSlab` data item selecting time index `k` of a dataset shaped `(nt, rest...)`.
///
/// The item declares the shape of the result without the time axis (`rest`, not
/// `1 rest`): VTK's XDMF 2 reader ("XDMF Reader" in ParaView) reads cell attributes on a
/// `2DSMesh` wrongly otherwise (it takes the whole dataset and fails on a temporary copy).
fn hyperslab(s: &mut String, indent: &str, k: usize, nt: usize, rest: &[usize], source: &str) {
    let rank = rest.len() + 1;
    let dims: Vec<String> = rest.iter().map(|d| d.to_string()).collect();
    let dims = dims.join(" ");
    let zeros = vec!["0"; rest.len()].join(" ");
    let ones = vec!["1"; rest.len()].join(" ");
    let _ = writeln!(
        s,
        "{indent}<DataItem ItemType=\"HyperSlab\" Dimensions=\"{dims}\" Type=\"HyperSlab\">"
    );
    // Three rows: start, stride, count.
    let _ = writeln!(
        s,
        "{indent}  <DataItem Dimensions=\"3 {rank}\" NumberType=\"UInt\" Format=\"XML\">\
         {k} {zeros} 1 {ones} 1 {dims}</DataItem>"
    );
    let _ = writeln!(
        s,
        "{indent}  <DataItem Dimensions=\"{nt} {dims}\" NumberType=\"Float\" Precision=\"8\" \
         Format=\"HDF\">{source}</DataItem>"
    );
    let _ = writeln!(s, "{indent}</DataItem>");
}

/// Opens the temporal collection `name` of the sidecar.
fn open_collection(s: &mut String, name: &str) {
    let _ = writeln!(
        s,
        "    <Grid Name=\"{name}\" GridType=\"Collection\" CollectionType=\"Temporal\">"
    );
}

/// Opens the grid of step `k`, at simulated time `t`, of the collection `name`.
fn open_step(s: &mut String, name: &str, k: usize, t: f64) {
    let _ = writeln!(
        s,
        "      <Grid Name=\"{name}_{k:06}\" GridType=\"Uniform\">"
    );
    let _ = writeln!(s, "        <Time Value=\"{}\"/>", time(t));
}

/// Shortest text that reads back as the same `f64` (callers only pass finite times).
fn time(t: f64) -> String {
    format!("{t:?}")
}

/// Escapes the five XML special characters.
pub(crate) fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Writes `text` to `path` atomically: to `<path>.tmp` in the same directory, then renamed
/// over `path`, so `path` is always either the old or the new document.
pub(crate) fn write_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    let tmp = temp_path(path);
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(text.as_bytes())?;
        file.flush()?;
        drop(file);
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// `<path>.tmp`, the scratch name [`write_atomic`] uses.
pub(crate) fn temp_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_os_string();
    name.push(".tmp");
    PathBuf::from(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_one_grid_per_step_and_only_for_logs_when_present() {
        let sc = Sidecar::new("run&1.h5", 3, 2, &["h", "u"], None);
        let text = sc.render(&[0.0, 0.5], &[]);
        assert_eq!(text.matches("<Time Value=").count(), 2);
        assert!(text.contains("<Time Value=\"0.5\"/>"));
        assert!(text.contains("run&amp;1.h5:/flow/h"));
        assert!(text.contains("Dimensions=\"4 3\""));
        // start / stride / count of the second step, and the declared extent (nt = 2).
        assert!(text.contains(">1 0 0 1 1 1 1 3 2</DataItem>"));
        assert!(text.contains("Dimensions=\"2 3 2\""));
        assert!(!text.contains("Polyvertex"));
        assert!(text.trim_end().ends_with("</Xdmf>"));

        let sc = Sidecar::new("r.h5", 3, 2, &["h"], Some(5));
        let text = sc.render(&[], &[1.0]);
        assert_eq!(text.matches("Polyvertex").count(), 1);
        assert!(text.contains(">0 0 0 1 1 1 1 5 2</DataItem>"));
        assert!(text.contains("r.h5:/logs/elements"));
    }

    #[test]
    fn escape_handles_all_specials() {
        assert_eq!(escape("a<b>&\"'"), "a&lt;b&gt;&amp;&quot;&apos;");
    }
}
