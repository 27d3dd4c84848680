use clap::Parser;
use rgc::scenario::{ScenarioKind, ScenarioParams};
use rgc::simulate::{SimOptions, default_config_for, run};

#[derive(Parser)]
struct Args {
    scenario: ScenarioKind,
    #[arg(long, default_value_t = 5.0)]
    target_speed_m_min: f64,
    #[arg(long)]
    obstacle: bool,
}

fn main() {
    let a = Args::parse();
    let mut p = ScenarioParams::new(a.scenario);
    p.target_speed_m_min = a.target_speed_m_min;
    p.obstacle = a.obstacle;
    let o = SimOptions { record_trace: std::env::var("RGC_DUMP").is_ok(), config: default_config_for(a.scenario) };
    let r = run(&p, &o);
    println!("{}", serde_json::to_string_pretty(&r).unwrap());
    if let (Ok(path), Some(tr)) = (std::env::var("RGC_DUMP"), r.trace.as_ref()) {
        let mut s = String::new();
        for k in 0..tr.t_s.len() {
            s += &format!("{} {:?} {:?} {:?} {}\n", tr.t_s[k], tr.tool_m[k], tr.target_m[k], tr.qd_cmd_rad_s[k], tr.velocity_scale[k]);
        }
        std::fs::write(path, s).unwrap();
    }
}
