occ_script: 1
tour: tour_is_self.yaml
steps: [{wait: 0}]
