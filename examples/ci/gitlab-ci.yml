# The golden-image suite split over three machines, for GitLab CI. Copy to
# .gitlab-ci.yml (or include it). `parallel: 3` starts three copies of the
# job with CI_NODE_INDEX = 1, 2, 3 and CI_NODE_TOTAL = 3; each checks its
# share of examples/scenes (scanline check --shard K/N: by scene file name,
# stable as scenes are added, together every scene once) and keeps its HTML
# report and JUnit file as artifacts; GitLab shows the JUnit files in the
# merge request's test report. tests/shard.rs runs the `scanline check` line
# below for every node and checks that together they ran the whole suite,
# each scene once.
golden:
  image: rust:1
  parallel: 3
  script:
    - cargo build --release --bin scanline
    - target/release/scanline check examples/scenes --golden tests/golden --shard ${CI_NODE_INDEX}/${CI_NODE_TOTAL} --junit junit/shard-${CI_NODE_INDEX}.xml --report report/shard-${CI_NODE_INDEX}
  artifacts:
    when: always
    name: golden-shard-${CI_NODE_INDEX}
    paths:
      - report/shard-${CI_NODE_INDEX}/
      - junit/shard-${CI_NODE_INDEX}.xml
    reports:
      junit: junit/shard-${CI_NODE_INDEX}.xml
